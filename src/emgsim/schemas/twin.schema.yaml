$schema: "https://json-schema.org/draft/2020-12/schema"
title: emgsim digital-twin cohort (config/twin.yaml)
description: Generator of the digital-twin synthetic cohort (emgsim.twin). Units are in the key names.
type: object
additionalProperties: false
required: [seed, model, sampling_rate_hz, excitation_dt_s, cycles_per_trial, participants, movement,
           participant_variability, cycle_variability, rest_excitation, excitation_floor, true_mapping, tracking,
           emg, goniometer, dropouts]
$defs:
  range:
    type: array
    items: {type: number}
    minItems: 2
    maxItems: 2
  nonneg_range:
    type: array
    items: {type: number, minimum: 0}
    minItems: 2
    maxItems: 2
  per_muscle_positive:
    type: object
    additionalProperties: false
    required: [BIClong, TRIlong, BRA, BRD]
    properties:
      BIClong: {type: number, exclusiveMinimum: 0}
      TRIlong: {type: number, exclusiveMinimum: 0}
      BRA: {type: number, exclusiveMinimum: 0}
      BRD: {type: number, exclusiveMinimum: 0}
properties:
  seed: {type: integer, minimum: 0, description: RNG seed; participant i uses the streams (seed, i, 0|1)}
  model: {type: string, description: elbow model file, relative to the repository root}
  sampling_rate_hz: {type: number, minimum: 1000, description: raw EMG and goniometer sampling rate (Hz)}
  excitation_dt_s: {type: number, exclusiveMinimum: 0, maximum: 0.05, description: excitation grid step (s)}
  cycles_per_trial:
    type: array
    items: {type: integer, minimum: 1}
    minItems: 2
    maxItems: 2
    description: inclusive range of cycles per trial
  participants:
    type: array
    minItems: 1
    items:
      type: object
      additionalProperties: false
      required: [id, sex, age_years, n_trials, format]
      properties:
        id: {type: string, pattern: "^[A-Za-z0-9_-]+$"}
        sex: {enum: [M, F]}
        age_years: {type: integer, minimum: 0}
        n_trials: {type: integer, minimum: 1}
        format: {enum: [csv, tsv, delimited, c3d]}
        absent:
          type: array
          items: {enum: [BIClong, TRIlong, BRA, BRD]}
          description: muscles without an EMG channel
        emg_counts_per_mv: {type: number, exclusiveMinimum: 0}
        angle_unit: {enum: [deg, rad]}
        angle_sign: {enum: [1, -1]}
  movement:
    type: object
    additionalProperties: false
    required: [cycle_duration_s, cycle_duration_range_s, peak_angle_deg, rest_angle_deg, peak_phase, pause_s, rest_s]
    properties:
      cycle_duration_s: {type: number, exclusiveMinimum: 0.2, description: mean onset-to-completion time (s)}
      cycle_duration_range_s: {$ref: "#/$defs/nonneg_range", description: every cycle's duration is clipped to it (s)}
      peak_angle_deg: {type: number, exclusiveMinimum: 0, maximum: 130, description: mean peak flexion (deg)}
      rest_angle_deg: {type: number, minimum: 0, maximum: 40, description: mean resting angle (deg)}
      peak_phase: {type: number, exclusiveMinimum: 0.1, exclusiveMaximum: 0.9, description: phase of peak flexion}
      pause_s: {$ref: "#/$defs/nonneg_range", description: pause between cycles, uniform range (s)}
      rest_s: {type: number, exclusiveMinimum: 0, description: rest before the first and after the last cycle (s)}
  participant_variability:
    type: object
    additionalProperties: false
    required: [duration_sd_s, peak_sd_deg, rest_sd_deg, gain_log_sd]
    properties:
      duration_sd_s: {type: number, minimum: 0}
      peak_sd_deg: {type: number, minimum: 0}
      rest_sd_deg: {type: number, minimum: 0}
      gain_log_sd: {type: number, minimum: 0}
  cycle_variability:
    type: object
    additionalProperties: false
    required: [duration_cv, peak_cv, peak_phase_sd]
    properties:
      duration_cv: {type: number, minimum: 0}
      peak_cv: {type: number, minimum: 0}
      peak_phase_sd: {type: number, minimum: 0}
  rest_excitation:
    type: object
    additionalProperties: false
    required: [flexors, triceps_search]
    properties:
      flexors: {type: number, minimum: 0, maximum: 1, description: tonic flexor excitation at rest}
      triceps_search: {$ref: "#/$defs/nonneg_range", description: bracket of the solved triceps tonic excitation}
  excitation_floor:
    type: object
    additionalProperties: false
    required: [min, triceps_burst_amplitude, triceps_burst_centre_offset_phase, triceps_burst_width_phase]
    properties:
      min: {type: number, minimum: 0, exclusiveMaximum: 1, description: lower excitation bound u_min}
      triceps_burst_amplitude: {type: number, minimum: 0, exclusiveMaximum: 1}
      triceps_burst_centre_offset_phase: {type: number, minimum: -0.5, maximum: 0.5}
      triceps_burst_width_phase: {type: number, exclusiveMinimum: 0, maximum: 1}
  true_mapping:
    type: object
    additionalProperties: false
    required: [shape_a, delay_s, peak_drive, gain_spread_log_sd]
    properties:
      shape_a:
        type: array
        items: {type: number, minimum: -3, exclusiveMaximum: 0}
        minItems: 2
        maxItems: 2
        description: uniform range of the shape factor A (calibration bounds [-3, 0))
      delay_s:
        type: array
        items: {type: number, minimum: 0, maximum: 0.1}
        minItems: 2
        maxItems: 2
        description: uniform range of the electromechanical delay (s) (calibration bounds [0, 0.1])
      peak_drive:
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 1}
        minItems: 2
        maxItems: 2
        description: uniform range of a group's largest drive over all trials (fraction of maximal drive)
      gain_spread_log_sd: {type: number, minimum: 0, description: per-muscle gain spread in a group (log sd)}
  tracking:
    type: object
    additionalProperties: false
    required: [window_margin_s, replay_tolerance_deg, collocation, weights, bounds, ipopt, jit]
    properties:
      window_margin_s: {type: number, minimum: 0, description: solve window margin before onset and after completion (s)}
      replay_tolerance_deg: {type: number, exclusiveMinimum: 0, description: replay RMS tolerance (deg)}
      replay_integrator: {enum: [cvodes, dopri5], default: cvodes, description: "integrator of the open-loop replay (model.yaml simulation.integrator: the same choice)"}
      collocation:
        type: object
        additionalProperties: false
        required: [scheme, degree]
        properties:
          scheme: {enum: [radau, legendre]}
          degree: {type: integer, minimum: 1, maximum: 9}
      weights:
        type: object
        additionalProperties: false
        required: [angle_per_deg2_s, excitation_per_s, excitation_rate_s]
        properties:
          angle_per_deg2_s: {type: number, exclusiveMinimum: 0}
          excitation_per_s: {type: number, minimum: 0}
          excitation_rate_s: {type: number, minimum: 0}
      bounds:
        type: object
        additionalProperties: false
        required: [activation, norm_tendon_force, norm_fiber_velocity, angle_deg]
        properties:
          activation: {$ref: "#/$defs/range"}
          norm_tendon_force: {$ref: "#/$defs/range"}
          norm_fiber_velocity: {$ref: "#/$defs/range"}
          angle_deg: {$ref: "#/$defs/range"}
      ipopt:
        type: object
        additionalProperties: false
        required: [tol, constr_viol_tol, max_iter]
        properties:
          tol: {type: number, exclusiveMinimum: 0}
          constr_viol_tol: {type: number, exclusiveMinimum: 0}
          max_iter: {type: integer, minimum: 1}
      jit: {type: boolean, description: JIT-compile the dynamics with the system C compiler}
  emg:
    type: object
    additionalProperties: false
    required: [gain_mv, carrier_band_hz, noise_mv, offset_mv, drift_mv, drift_hz, mains_hz, mains_mv,
               artefact_probability, artefact_hz, artefact_mv, crosstalk]
    properties:
      gain_mv: {$ref: "#/$defs/per_muscle_positive", description: EMG RMS (mV) at full drive}
      carrier_band_hz: {$ref: "#/$defs/nonneg_range"}
      noise_mv: {type: number, minimum: 0}
      offset_mv: {type: number, minimum: 0}
      drift_mv: {type: number, minimum: 0}
      drift_hz: {$ref: "#/$defs/nonneg_range"}
      mains_hz: {type: number, exclusiveMinimum: 0}
      mains_mv: {type: number, minimum: 0}
      artefact_probability: {type: number, minimum: 0, maximum: 1}
      artefact_hz: {$ref: "#/$defs/nonneg_range"}
      artefact_mv: {type: number, minimum: 0}
      crosstalk: {type: number, minimum: 0, maximum: 1}
  goniometer:
    type: object
    additionalProperties: false
    required: [noise_deg]
    properties:
      noise_deg: {type: number, minimum: 0}
  dropouts:
    type: object
    additionalProperties: false
    required: [max_per_trial, max_length_samples]
    properties:
      max_per_trial: {type: integer, minimum: 0}
      max_length_samples: {type: integer, minimum: 1}
