$schema: "https://json-schema.org/draft/2020-12/schema"
description: emgsim study configuration (config/config.yaml)
type: object
properties:
  participants:
    type: string
    description: path of the participants sheet (TSV)
  scenarios:
    type: string
    description: path of the scenario definitions (config/scenarios.yaml)
  raw_root:
    type: string
    description: folder the sheet's trial paths are relative to
  io:
    type: object
    properties:
      max_gap_samples:
        type: integer
        minimum: 0
        description: longest run of missing samples that is interpolated
    required: [max_gap_samples]
    additionalProperties: false
  preprocess:
    type: object
    properties:
      bandpass_low_hz: {type: number, exclusiveMinimum: 0, description: band-pass lower cut-off (Hz)}
      bandpass_high_hz: {type: number, exclusiveMinimum: 0, description: band-pass upper cut-off (Hz)}
      bandpass_order: {type: integer, minimum: 1, maximum: 10, description: Butterworth design order per edge}
      envelope_cutoff_hz: {type: number, exclusiveMinimum: 0, description: envelope low-pass cut-off (Hz)}
      envelope_order: {type: integer, minimum: 1, maximum: 10, description: envelope Butterworth order}
      cutoff_convention:
        enum: [per_pass, effective]
        description: whether cut-offs are the designed filter's -3 dB point or the zero-lag response's
      resample_dt_s: {type: number, exclusiveMinimum: 0, maximum: 0.05, description: simulation time step (s)}
    required: [bandpass_low_hz, bandpass_high_hz, bandpass_order, envelope_cutoff_hz, envelope_order,
               cutoff_convention, resample_dt_s]
    additionalProperties: false
  segmentation:
    type: object
    properties:
      angle_lowpass_hz: {type: number, exclusiveMinimum: 0, description: angle low-pass before detection (Hz)}
      min_excursion_deg: {type: number, exclusiveMinimum: 0, description: minimum flexion peak prominence (deg)}
      onset_threshold_deg: {type: number, exclusiveMinimum: 0, description: onset/completion threshold (deg)}
      min_cycle_s: {type: number, exclusiveMinimum: 0, description: shortest plausible cycle (s)}
      emg_threshold: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1,
                      description: EMG burst threshold as a fraction of the flexor envelope range}
    required: [angle_lowpass_hz, min_excursion_deg, onset_threshold_deg, min_cycle_s, emg_threshold]
    additionalProperties: false
required: [participants, scenarios, raw_root, io, preprocess, segmentation]
