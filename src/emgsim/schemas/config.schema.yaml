$schema: "https://json-schema.org/draft/2020-12/schema"
# The one home of every study parameter's type, bounds, default and description (emgsim.config reads it; the
# workflow validates config/config.yaml against it at start-up and fills the defaults). config/config.yaml
# states the study's values with their sources; a key left out there takes the default below.
# Every number has both bounds (issue 16). The lower ones are physical (a rate, a duration > 0); the upper ones
# are plausibility limits an order of magnitude or more beyond any sensible value, there to catch a unit
# mistake (ms written as s, Hz as kHz) or a typo before it reaches a job. Bounds that guard memory or run time
# say so: preprocess.resample_dt_s >= 1e-4 s (5e-9 s was accepted and a preprocess job was OOM-killed at
# 22.8 GB), outcomes.spectrum_resolution_hz >= 0.001 Hz (the periodogram length is 1 / (resolution x dt)),
# mqi.sensitivity.n_samples <= 1e6, excitation_mapping.fit.max_nfev <= 1e4 (each one a forward simulation).
description: emgsim study configuration (config/config.yaml)
type: object
additionalProperties: false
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
    minLength: 1
    description: >
      folder the sheet's trial paths are relative to (relative to the working directory). Resolved (realpath:
      '..' and symlinks followed) when the workflow starts; it must lie inside the working directory (the
      project) unless allow_external_data_root is true, and every trial file must resolve to a path inside it
  allow_external_data_root:
    type: boolean
    default: false
    description: >
      true allows a raw_root outside the working directory (e.g. an absolute path to a shared data mount); the
      trial files must still resolve inside raw_root, and the provenance manifest then records their absolute
      paths, which are machine-specific. The filesystem root is never accepted
  reference_data:
    type: ["string", "null"]
    default: null
    description: >
      folder holding the published reference data the study compares with (table3.csv, table4.csv,
      literature_tables.yaml, claims.yaml); null = the copy bundled with emgsim (emgsim/data/reference)
  figure_formats:
    type: array
    items: {enum: [png, pdf, svg]}
    minItems: 1
    uniqueItems: true
    contains: {const: png}
    default: [png, pdf]
    description: >
      file formats of the paper figures (results/figures/<mode>/<figure>.<format>); png is required (the
      Snakemake report shows it), pdf embeds its fonts as TrueType (pdf.fonttype 42), svg is for editing
  io:
    type: object
    default: {}
    additionalProperties: false
    properties:
      max_gap_samples:
        type: integer
        maximum: 100000
        minimum: 0
        default: 10
        description: longest run of missing samples that is linearly interpolated (samples of the channel's own rate)
      angle_plausible_deg:
        type: array
        items: {type: number, minimum: -360, maximum: 360}
        minItems: 2
        maxItems: 2
        default: [-30.0, 180.0]
        description: >
          [low, high] - every elbow angle sample after the conversion to degrees (angle_unit, angle_calibration,
          angle_sign) must lie within it, else the trial is rejected as a unit or calibration mistake in the
          participants sheet (deg); elbow anatomy, with a margin for hyperextension and goniometer offsets
      emg_plausible_max_mv:
        type: number
        maximum: 1000
        exclusiveMinimum: 0
        default: 20.0
        description: >
          largest plausible |EMG| after emg_scale_to_mv (mV); a larger value rejects the trial as a wrong
          emg_scale_to_mv (microvolts or ADC counts passed as mV). Surface EMG rarely exceeds ~5 mV (De Luca 1997)
  simulation:
    type: object
    default: {}
    additionalProperties: false
    properties:
      start_angle_deg:
        type: number
        minimum: -30
        maximum: 180
        default: 16.0
        description: >
          elbow angle (deg) a participant without a goniometer starts its simulations from, unless the sheet
          gives its own start_angle_deg
  preprocess:
    type: object
    default: {}
    additionalProperties: false
    description: EMG preprocessing, paper §2.2
    properties:
      bandpass_low_hz: {type: number, exclusiveMinimum: 0, maximum: 10000, default: 20.0, description: band-pass lower cut-off (Hz), paper §2.2}
      bandpass_high_hz: {type: number, exclusiveMinimum: 0, maximum: 10000, default: 450.0, description: band-pass upper cut-off (Hz), paper §2.2}
      bandpass_order: {type: integer, minimum: 1, maximum: 10, default: 4, description: Butterworth design order per band edge, paper §2.2}
      envelope_cutoff_hz: {type: number, exclusiveMinimum: 0, maximum: 100, default: 5.0, description: linear-envelope low-pass cut-off (Hz), paper §2.2}
      envelope_order: {type: integer, minimum: 1, maximum: 10, default: 4, description: envelope Butterworth order (our choice)}
      cutoff_convention:
        enum: [per_pass, effective]
        default: per_pass
        description: whether cut-offs are the designed filter's -3 dB point (per_pass) or the zero-lag response's
      resample_dt_s: {type: number, minimum: 1.0e-4, maximum: 0.05, default: 0.005, description: "simulation time step the envelopes are resampled to (s); at least 0.1 ms (10 kHz, far above an envelope's bandwidth): every array and integrator output scales with 1/dt, and 5e-9 s exhausted memory (OOM-killed at 22.8 GB)"}
  segmentation:
    type: object
    default: {}
    additionalProperties: false
    description: cycle segmentation (onset to completion of one flexion-extension cycle, paper §2.5)
    properties:
      angle_lowpass_hz: {type: number, exclusiveMinimum: 0, maximum: 100, default: 6.0, description: zero-lag low-pass of the angle before detection (Hz)}
      min_excursion_deg: {type: number, exclusiveMinimum: 0, maximum: 180, default: 20.0, description: minimum flexion peak prominence (deg)}
      onset_threshold_deg: {type: number, exclusiveMinimum: 0, maximum: 90, default: 1.0, description: onset/completion = angle within this of the trough (deg)}
      min_cycle_s: {type: number, exclusiveMinimum: 0, maximum: 600, default: 1.0, description: shortest plausible cycle (s)}
      emg_threshold: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.3,
                      description: EMG segmentation burst threshold, fraction of the flexor envelope range}
      cycle_duration_s:
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 600}
        minItems: 2
        maxItems: 2
        default: [1.5, 4.0]
        description: "[shortest, longest] plausible cycle duration (s); a cycle outside is flagged implausible in cycles.tsv"
      max_cycle_deviation: {type: number, exclusiveMinimum: 0, maximum: 10, default: 0.35,
                            description: "a cycle deviating from the trial's median duration by more than this share of it is flagged irregular (-)"}
  outcomes:
    type: object
    default: {}
    additionalProperties: false
    description: outcome-measure parameters (emgsim.study.outcomes.OutcomeParams), paper §2.5 and §2.8
    properties:
      trend_cutoff_hz: {type: number, exclusiveMinimum: 0, maximum: 100, default: 2.0, description: low-pass cut-off of the net moment's smooth trend (Hz)}
      trend_filter_order: {type: integer, minimum: 1, maximum: 10, default: 4, description: Butterworth order per pass of the trend filter}
      tremor_band_hz: {type: array, items: {type: number, exclusiveMinimum: 0, maximum: 100}, minItems: 2, maxItems: 2, default: [3.0, 15.0],
                       description: band searched for the dominant tremor component (Hz)}
      spectrum_resolution_hz: {type: number, minimum: 0.001, maximum: 10, default: 0.05, description: coarse periodogram bin (Hz)}
      min_window_periods: {type: number, exclusiveMinimum: 0, maximum: 100, default: 1.0, description: a tremor window holds at least this many periods of the band's low edge}
  similarity_points:
    type: integer
    maximum: 10001
    minimum: 11
    default: 101
    description: points of the time-normalised waveform comparison (101 = 1 % steps), paper §2.5
  mqi:
    type: object
    default: {}
    additionalProperties: false
    description: Movement Quality Index, paper §2.7
    properties:
      weights:
        description: equal | table4 | explicit component weights
        default: equal
        oneOf:
          - enum: [equal, table4]
          - type: object
            properties:
              kinematic: {type: number, minimum: 0, maximum: 1000}
              moment: {type: number, minimum: 0, maximum: 1000}
              stability: {type: number, minimum: 0, maximum: 1000}
            required: [kinematic, moment, stability]
            additionalProperties: false
      kinematic_method: {enum: [rom_ratio, peak_flexion_ratio, angle_correlation], default: rom_ratio, description: kinematic score formula}
      stability_method: {enum: [family_max, baseline_ratio], default: family_max, description: stability score formula}
      sensitivity:
        type: object
        default: {}
        additionalProperties: false
        description: weight sensitivity (Dirichlet samples on the weight simplex)
        properties:
          n_samples: {type: integer, minimum: 10, maximum: 1000000, default: 2000, description: Dirichlet weight samples}
          seed: {type: integer, minimum: 0, maximum: 4294967295, default: 0, description: RNG seed}
          concentration: {type: number, exclusiveMinimum: 0, maximum: 1000, default: 1.0, description: Dirichlet concentration (1 = uniform)}
  claims:
    type: object
    default: {}
    additionalProperties: false
    description: decision thresholds of the claim-by-claim comparison (emgsim.report.claims.ClaimTolerances)
    properties:
      ratio_abs: {type: number, minimum: 0, maximum: 10, default: 0.10, description: "|our ratio to healthy - paper's ratio| for a quantitative yes"}
      mqi_points: {type: number, minimum: 0, maximum: 100, default: 5.0, description: MQI values within this many points count as reproduced}
      phase_pct: {type: number, minimum: 0, maximum: 100, default: 5.0, description: similar phase within this share of the cycle (%)}
      preserved_correlation: {type: number, minimum: 0, maximum: 1, default: 0.99, description: angle r to healthy counted as kinematics preserved}
      return_fraction_of_rom: {type: number, minimum: 0, maximum: 10, default: 0.05, description: "|return error| above this x healthy ROM = no full return"}
      similar_mqi_points: {type: number, minimum: 0, maximum: 100, default: 5.0, description: two MQIs similar within this many points}
      input_ratio_abs: {type: number, minimum: 0, maximum: 10, default: 0.02, description: scenario input ratios must follow the scenario definition within this}
      end_deviation_fraction: {type: number, minimum: 0, maximum: 1, default: 0.25, description: minimal deviation at movement start/end, share of the largest}
  excitation_mapping:
    type: object
    default: {}
    additionalProperties: false
    description: >
      how normalised EMG envelopes become muscle excitations (emgsim.study.calibration): u_m(t) = f_A(g_G(m)
      e_m(t - d)). Both modes are always simulated; `mode` is the active one (screening, representative,
      notebooks).
    properties:
      mode:
        enum: [paper, calibrated]
        default: calibrated
        description: active mode; paper = envelope is the excitation (paper §2.2-2.3), calibrated = fitted mapping
      groups:
        description: muscles sharing one gain (group -> muscles); per_muscle = one gain each
        default: {flexors: [BIClong, BRA, BRD], extensors: [TRIlong]}
        oneOf:
          - const: per_muscle
          - type: object
            minProperties: 1
            additionalProperties:
              type: array
              items: {type: string}
              minItems: 1
              uniqueItems: true
      bounds:
        type: object
        default: {}
        additionalProperties: false
        properties:
          gain:
            type: array
            items: {type: number, exclusiveMinimum: 0, maximum: 1}
            minItems: 2
            maxItems: 2
            default: [0.005, 1.0]
            description: "[lower, upper] gain g (-)"
          shape_a:
            type: array
            items: {type: number, minimum: -3, maximum: 0}
            minItems: 2
            maxItems: 2
            default: [-3.0, 0.0]
            description: "[lower, upper] shape factor A (-); 0 = linear limit"
          delay_s:
            type: array
            items: {type: number, minimum: 0, maximum: 1}
            minItems: 2
            maxItems: 2
            default: [0.0, 0.1]
            description: "[lower, upper] electromechanical delay d (s)"
      fit_shape: {type: boolean, default: true, description: fit A (true) or keep fit.initial_shape_a}
      calibration_cycles:
        type: object
        default: {}
        additionalProperties: false
        properties:
          trial:
            type: [string, "null"]
            default: null
            description: trial whose first cycles calibrate; null = the participant's first trial
          n_cycles: {type: integer, minimum: 1, maximum: 1000, default: 3, description: that many first cycles calibrate; every other cycle is held out}
      unrecorded_muscles:
        description: rule for muscles without EMG, for all or per muscle (zero = paper §2.3; synergist:<muscle>)
        default: zero
        oneOf:
          - {type: string, pattern: "^(zero|synergist:[A-Za-z0-9_]+)$"}
          - type: object
            additionalProperties: {type: string, pattern: "^(zero|synergist:[A-Za-z0-9_]+)$"}
      fit:
        type: object
        default: {}
        additionalProperties: false
        properties:
          initial_shape_a: {type: number, minimum: -3, maximum: 0, default: -0.5, description: A the forward fit starts from}
          delay_grid_step_s: {type: number, exclusiveMinimum: 0, maximum: 0.1, default: 0.005, description: inverse-fit delay grid step (s)}
          angle_lowpass_hz: {type: number, exclusiveMinimum: 0, maximum: 100, default: 6.0, description: angle low-pass before differentiation (Hz)}
          integrator: {enum: [cvodes, dopri5], default: cvodes, description: "integrator of the forward fit (model.yaml simulation.integrator: the same choice)"}
          rtol: {type: number, minimum: 1.0e-14, maximum: 0.1, default: 1.0e-5, description: integrator rtol during the fit}
          atol: {type: number, minimum: 1.0e-14, maximum: 0.1, default: 1.0e-5, description: integrator atol during the fit}
          max_nfev: {type: integer, minimum: 1, maximum: 10000, default: 15, description: cap on the forward fit's residual evaluations}
  audit:
    type: object
    default: {}
    additionalProperties: false
    description: checks of the paper's own numbers in results/paper/audit.md (emgsim.report.audit)
    properties:
      gravity_bound_factor: {type: number, minimum: 1, maximum: 100, default: 2.0, description: "the paper's healthy peak net moment is inconsistent with its peak flexion above this factor x our model's gravity moment at that angle (-)"}
  screening:
    type: object
    default: {}
    additionalProperties: false
    description: dataset screening thresholds and the representative choice (paper §3.1)
    properties:
      representative:
        type: ["string", "null"]
        pattern: "^[A-Za-z0-9_-]+$"
        default: null
        description: participant id forced as the representative (override); null = automatic
      allow_flagged: {type: boolean, default: false, description: continue with flagged data when no dataset passes}
      rest_guard_s: {type: number, exclusiveMinimum: 0, maximum: 60, default: 0.3, description: rest excludes samples this close to a cycle (s)}
      rest_required_s: {type: number, exclusiveMinimum: 0, maximum: 600, default: 1.0, description: "the rest-based criteria (baseline, SNR) need at least this much rest, else not_evaluated (s)"}
      spectral_segment_s: {type: number, minimum: 0.01, maximum: 600, default: 2.0, description: Welch segment length of the spectral criteria (s)}
      baseline:
        type: object
        default: {}
        additionalProperties: false
        properties:
          baseline_lowpass_hz: {type: number, exclusiveMinimum: 0, maximum: 100, default: 1.0, description: slow-baseline low-pass (Hz)}
          max_baseline_drift_ratio: {type: number, exclusiveMinimum: 0, maximum: 100, default: 0.5, description: max rest-baseline RMS / active band-passed RMS (-)}
      saturation:
        type: object
        default: {}
        additionalProperties: false
        properties:
          saturation_tolerance_frac: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5, default: 0.001, description: at an extreme = within this share of the range (-)}
          saturation_min_run_samples: {type: integer, minimum: 2, maximum: 100000, default: 3, description: a flat top is at least this many consecutive samples}
          angle_min_flat_s: {type: number, exclusiveMinimum: 0, maximum: 10, default: 0.2, description: "goniometer flat top: a run inside the cycles at their extreme angle lasting at least this long (s)"}
          max_saturation_fraction: {type: number, minimum: 0, maximum: 1, default: 0.001, description: max share of samples in flat tops (-)}
      outlier:
        type: object
        default: {}
        additionalProperties: false
        properties:
          max_outlier_ratio: {type: number, exclusiveMinimum: 0, maximum: 1.0e+6, default: 125.0, description: "max distance of a raw EMG sample from the trial's median in robust SDs (1.4826 MAD) (-)"}
      motion:
        type: object
        default: {}
        additionalProperties: false
        properties:
          motion_band_hz:
            type: array
            items: {type: number, exclusiveMinimum: 0, maximum: 10000}
            minItems: 2
            maxItems: 2
            default: [1.0, 20.0]
            description: motion-artefact band [low, high] (Hz)
          max_low_freq_power_frac: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.1, description: max share of raw power in the motion band (-)}
      mains:
        type: object
        default: {}
        additionalProperties: false
        properties:
          mains_hz:
            type: array
            items: {type: number, exclusiveMinimum: 0, maximum: 10000}
            minItems: 1
            default: [50.0, 60.0]
            description: candidate mains frequencies (Hz)
          mains_halfwidth_hz: {type: number, exclusiveMinimum: 0, maximum: 50, default: 1.0, description: half width of each line band (Hz)}
          mains_floor_hz:
            type: array
            items: {type: number, exclusiveMinimum: 0, maximum: 10000}
            minItems: 2
            maxItems: 2
            default: [3.0, 8.0]
            description: local floor band on either side of each line (Hz)
          max_mains_power_frac: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.05, description: max line power above floor / EMG-band power (-)}
      snr:
        type: object
        default: {}
        additionalProperties: false
        properties:
          min_snr_db: {type: number, minimum: -100, maximum: 100, default: 6.0, description: minimum active/rest RMS ratio (dB)}
          loaded_rest_level_frac: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.2,
                                   description: "rest not quiet (SNR not_evaluated) when the median rest envelope exceeds this share of the trial's envelope peak (-) ..."}
          loaded_rest_mdf_tolerance: {type: number, exclusiveMinimum: 0, maximum: 10, default: 0.2,
                                      description: "... and the rest EMG's median frequency lies within this relative distance of the active EMG's (-)"}
      timing:
        type: object
        default: {}
        additionalProperties: false
        properties:
          burst_threshold_frac: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.3, description: burst onset/offset level, share of the envelope range}
          burst_pre_onset_s: {type: number, minimum: 0, maximum: 60, default: 0.3, description: burst window start before movement onset (s)}
          max_jitter_pct: {type: number, exclusiveMinimum: 0, maximum: 100, default: 7.5, description: max SD of burst onset/offset across cycles (% cycle)}
      movement:
        type: object
        default: {}
        additionalProperties: false
        properties:
          n_phase_points: {type: integer, minimum: 3, maximum: 10001, default: 101, description: points of the time-normalised cycle}
          min_angle_correlation: {type: number, minimum: -1, maximum: 1, default: 0.95, description: min correlation of a cycle's angle with the trial mean}
          max_duration_cv: {type: number, exclusiveMinimum: 0, maximum: 10, default: 0.15, description: max coefficient of variation of cycle durations}
          max_implausible_cycle_frac: {type: number, minimum: 0, maximum: 1, default: 0.0,
                                       description: "max share of a trial's cycles flagged implausible in cycles.tsv (segmentation.cycle_duration_s, max_cycle_deviation)"}
      consistency:
        type: object
        default: {}
        additionalProperties: false
        description: >-
          dynamic consistency (emgsim.study.consistency; our criterion after §3.1 "smooth, physiologically
          plausible forward dynamic behaviour"): per cycle the Pearson r of the moment inverse dynamics requires
          along the recorded angle and the moment the normalised EMG (paper mapping) produces along it; not
          applicable without an angle
        properties:
          min_moment_correlation: {type: number, minimum: -1, maximum: 1, default: 0.5, description: "min median r over a participant's cycles (-); consistent twin data 0.94-0.96, the independently drawn cohort -0.21 to -0.05"}
      forward_dynamics:
        type: object
        default: {}
        additionalProperties: false
        description: baseline simulation checks; the joint range is the model's (config/model.yaml elbow.range_deg)
        properties:
          pin_tolerance_deg: {type: number, minimum: 0, maximum: 90, default: 1.0, description: angle within this of a limit counts as pinned (deg)}
          max_pinned_fraction: {type: number, minimum: 0, maximum: 1, default: 0.05, description: max share of simulated time pinned at a limit}
required: [participants, scenarios, model, raw_root]
