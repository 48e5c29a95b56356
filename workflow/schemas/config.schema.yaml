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
  outcomes:
    type: object
    description: outcome-measure parameters (emgsim.outcomes.OutcomeParams); unknown keys are errors
    properties:
      trend_cutoff_hz: {type: number, exclusiveMinimum: 0}
      trend_filter_order: {type: integer, minimum: 1, maximum: 10}
      tremor_band_hz: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2}
      spectrum_resolution_hz: {type: number, exclusiveMinimum: 0}
      min_window_periods: {type: number, exclusiveMinimum: 0}
    additionalProperties: false
  similarity_points:
    type: integer
    minimum: 11
    description: points of the time-normalised waveform comparison (101 = 1 % steps)
  mqi:
    type: object
    properties:
      weights:
        description: equal | table4 | explicit component weights
        oneOf:
          - enum: [equal, table4]
          - type: object
            properties:
              kinematic: {type: number, minimum: 0}
              moment: {type: number, minimum: 0}
              stability: {type: number, minimum: 0}
            required: [kinematic, moment, stability]
            additionalProperties: false
      kinematic_method: {enum: [rom_ratio, peak_flexion_ratio, angle_correlation]}
      stability_method: {enum: [family_max, baseline_ratio]}
      sensitivity:
        type: object
        properties:
          n_samples: {type: integer, minimum: 10}
          seed: {type: integer, minimum: 0}
          concentration: {type: number, exclusiveMinimum: 0}
        required: [n_samples, seed, concentration]
        additionalProperties: false
    required: [weights, kinematic_method, stability_method, sensitivity]
    additionalProperties: false
  claims:
    type: object
    description: decision thresholds of the claim-by-claim comparison (emgsim.paper.ClaimTolerances)
    additionalProperties: {type: number, minimum: 0}
required: [participants, scenarios, raw_root, io, preprocess, segmentation, outcomes, similarity_points, mqi,
           claims]
