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
  model:
    type: string
    description: path of the elbow model definition (config/model.yaml)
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
    description: outcome-measure parameters (emgsim.study.outcomes.OutcomeParams); unknown keys are errors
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
    description: decision thresholds of the claim-by-claim comparison (emgsim.report.claims.ClaimTolerances)
    additionalProperties: {type: number, minimum: 0}
  screening:
    type: object
    description: dataset screening thresholds and the representative choice (paper §3.1)
    properties:
      representative:
        type: ["string", "null"]
        pattern: "^[A-Za-z0-9_-]+$"
        description: participant id forced as the representative (override); null = automatic
      allow_flagged: {type: boolean, description: continue with flagged data when no dataset passes}
      rest_guard_s: {type: number, exclusiveMinimum: 0, description: rest excludes samples this close to a cycle (s)}
      spectral_segment_s: {type: number, exclusiveMinimum: 0, description: Welch segment length (s)}
      baseline:
        type: object
        properties:
          baseline_lowpass_hz: {type: number, exclusiveMinimum: 0, description: slow-baseline low-pass (Hz)}
          max_baseline_drift_ratio: {type: number, exclusiveMinimum: 0, description: max drift ratio (-)}
        required: [baseline_lowpass_hz, max_baseline_drift_ratio]
        additionalProperties: false
      saturation:
        type: object
        properties:
          saturation_tolerance_frac: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5}
          saturation_min_run_samples: {type: integer, minimum: 2}
          max_saturation_fraction: {type: number, minimum: 0, maximum: 1}
        required: [saturation_tolerance_frac, saturation_min_run_samples, max_saturation_fraction]
        additionalProperties: false
      motion:
        type: object
        properties:
          motion_band_hz:
            type: array
            items: {type: number, exclusiveMinimum: 0}
            minItems: 2
            maxItems: 2
            description: motion-artefact band [low, high] (Hz)
          max_low_freq_power_frac: {type: number, exclusiveMinimum: 0, maximum: 1}
        required: [motion_band_hz, max_low_freq_power_frac]
        additionalProperties: false
      mains:
        type: object
        properties:
          mains_hz:
            type: array
            items: {type: number, exclusiveMinimum: 0}
            minItems: 1
            description: candidate mains frequencies (Hz)
          mains_halfwidth_hz: {type: number, exclusiveMinimum: 0}
          mains_floor_hz:
            type: array
            items: {type: number, exclusiveMinimum: 0}
            minItems: 2
            maxItems: 2
          max_mains_power_frac: {type: number, exclusiveMinimum: 0, maximum: 1}
        required: [mains_hz, mains_halfwidth_hz, mains_floor_hz, max_mains_power_frac]
        additionalProperties: false
      snr:
        type: object
        properties:
          min_snr_db: {type: number, description: minimum SNR (dB)}
        required: [min_snr_db]
        additionalProperties: false
      timing:
        type: object
        properties:
          burst_threshold_frac: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
          burst_pre_onset_s: {type: number, minimum: 0, description: burst window start before onset (s)}
          max_jitter_pct: {type: number, exclusiveMinimum: 0, maximum: 100}
        required: [burst_threshold_frac, burst_pre_onset_s, max_jitter_pct]
        additionalProperties: false
      movement:
        type: object
        properties:
          n_phase_points: {type: integer, minimum: 3}
          min_angle_correlation: {type: number, minimum: -1, maximum: 1}
          max_duration_cv: {type: number, exclusiveMinimum: 0}
        required: [n_phase_points, min_angle_correlation, max_duration_cv]
        additionalProperties: false
      forward_dynamics:
        type: object
        properties:
          joint_range_deg:
            type: array
            items: {type: number}
            minItems: 2
            maxItems: 2
            description: elbow joint range [lower, upper] (deg)
          pin_tolerance_deg: {type: number, minimum: 0}
          max_pinned_fraction: {type: number, minimum: 0, maximum: 1}
        required: [joint_range_deg, pin_tolerance_deg, max_pinned_fraction]
        additionalProperties: false
    required: [representative, allow_flagged, rest_guard_s, spectral_segment_s, baseline, saturation, motion,
               mains, snr, timing, movement, forward_dynamics]
    additionalProperties: false
required: [participants, scenarios, model, raw_root, io, preprocess, segmentation, screening, outcomes, similarity_points,
           mqi, claims]
