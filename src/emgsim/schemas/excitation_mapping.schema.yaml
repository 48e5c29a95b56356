$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  excitation_mapping block of config/config.yaml (emgsim.study.calibration.spec_from_config): how normalised
  EMG envelopes become muscle excitations. To be merged into config.schema.yaml as
  properties.excitation_mapping.
type: object
properties:
  mode:
    enum: [paper, calibrated]
    description: paper = envelope is the excitation (paper §2.2-2.3); calibrated = fitted mapping
  groups:
    description: muscles sharing one gain; per_muscle = one gain each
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
    properties:
      gain:
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 1}
        minItems: 2
        maxItems: 2
        description: "[lower, upper] gain g (-)"
      shape_a:
        type: array
        items: {type: number, minimum: -3, maximum: 0}
        minItems: 2
        maxItems: 2
        description: "[lower, upper] shape factor A (-)"
      delay_s:
        type: array
        items: {type: number, minimum: 0, maximum: 1}
        minItems: 2
        maxItems: 2
        description: "[lower, upper] electromechanical delay d (s)"
    additionalProperties: false
  fit_shape:
    type: boolean
    description: fit A (true) or keep fit.initial_shape_a
  calibration_cycles:
    type: object
    properties:
      trial:
        type: [string, "null"]
        description: trial whose first cycles calibrate; null = the participant's first trial
      n_cycles:
        type: integer
        minimum: 1
        description: that many first cycles calibrate; every other cycle is held out
    additionalProperties: false
  unrecorded_muscles:
    description: rule for muscles without EMG, for all or per muscle
    oneOf:
      - {type: string, pattern: "^(zero|synergist:[A-Za-z0-9_]+)$"}
      - type: object
        additionalProperties: {type: string, pattern: "^(zero|synergist:[A-Za-z0-9_]+)$"}
  fit:
    type: object
    properties:
      initial_shape_a: {type: number, minimum: -3, maximum: 0}
      delay_grid_step_s: {type: number, exclusiveMinimum: 0, maximum: 0.1}
      angle_lowpass_hz: {type: number, exclusiveMinimum: 0}
      rtol: {type: number, exclusiveMinimum: 0}
      atol: {type: number, exclusiveMinimum: 0}
      max_nfev: {type: integer, minimum: 1}
    additionalProperties: false
  consistency:
    type: object
    properties:
      min_moment_correlation:
        type: number
        minimum: -1
        maximum: 1
        description: dynamic-consistency criterion threshold (emgsim.study.consistency)
    additionalProperties: false
required: [mode]
additionalProperties: false
