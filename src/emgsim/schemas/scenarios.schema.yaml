# JSON Schema (draft 2020-12, written in YAML) for config/scenarios.yaml: the declarative virtual-impairment
# scenarios of paper §2.4. emgsim.study.scenarios.load_scenarios validates against this file and then runs the
# checks a schema cannot express (distinct scenario names, window order, edge width vs window length).
# Adding an operator: one entry in $defs/operator (enum + if/then) and one $defs/<name> block here, plus its
# dataclass and apply function registered in emgsim.study.scenarios.OPERATORS.
$schema: "https://json-schema.org/draft/2020-12/schema"
$id: "emgsim/scenarios.schema.yaml"
title: emgsim virtual-impairment scenarios
description: >-
  A healthy baseline (no operator) plus families of scenarios; each scenario is an ordered list of operators
  applied to one cycle of normalised activations (paper §2.4). After all operators the excitations are clipped
  to [0, 1] and the clipped fraction per muscle is recorded.
type: object
additionalProperties: false
required: [baseline, families]
properties:
  baseline:
    description: >-
      The unmodified reference condition (paper §2.4.4 "used as a reference (healthy) condition"). It has no
      operators and belongs to every family.
    type: object
    additionalProperties: false
    required: [name, level_label]
    properties:
      name: {$ref: "#/$defs/scenario_name"}
      level_label: {$ref: "#/$defs/level_label"}
      paper_condition: {$ref: "#/$defs/paper_condition"}
      description: {type: string, description: Free text shown in reports.}
  templates:
    description: >-
      Free-form blocks reused by levels through YAML anchors and merge keys (`<<: *name`). Not read by the
      loader; only what a level takes from a template is validated (as part of that level).
    type: object
  families:
    description: >-
      Scenario families (one impairment mechanism each), in report order. Keys are family names; each family
      lists its levels in order of increasing severity.
    type: object
    minProperties: 1
    propertyNames:
      pattern: "^[A-Za-z][A-Za-z0-9_]*$"
      maxLength: 64
    additionalProperties: {$ref: "#/$defs/family"}
$defs:
  scenario_name:
    description: >-
      Scenario name; used as a file name (results/scenarios/{participant}/{name}.sto), so letters, digits, '_'
      and '-' only, starting with a letter. Must be distinct across the whole file.
    type: string
    pattern: "^[A-Za-z][A-Za-z0-9_-]*$"
    maxLength: 64
  level_label:
    description: Human-readable level shown in figure legends, e.g. "-20 %" or "mild".
    type: string
    minLength: 1
    maxLength: 40
  paper_condition:
    description: >-
      The condition name this scenario has in the paper's Table 4 (shared/paper/table4.csv, column
      'condition'), for side-by-side comparison; omit for scenarios the paper does not have.
    type: string
    minLength: 1
  muscle:
    description: >-
      A model muscle (emgsim.MUSCLES, paper §2.3). load_scenarios replaces this enum by the muscles it is given.
    type: string
    enum: [BIClong, TRIlong, BRA, BRD]
  muscle_list:
    description: Distinct model muscles the operator acts on.
    type: array
    minItems: 1
    uniqueItems: true
    items: {$ref: "#/$defs/muscle"}
  family:
    type: object
    additionalProperties: false
    required: [levels]
    properties:
      description: {type: string, description: Free text shown in reports.}
      levels:
        description: The family's scenarios in order of increasing severity (the baseline is prepended).
        type: array
        minItems: 1
        items: {$ref: "#/$defs/scenario"}
  scenario:
    type: object
    additionalProperties: false
    required: [name, level_label, operators]
    properties:
      name: {$ref: "#/$defs/scenario_name"}
      level_label: {$ref: "#/$defs/level_label"}
      paper_condition: {$ref: "#/$defs/paper_condition"}
      description: {type: string, description: Free text shown in reports.}
      operators:
        description: Operators applied in this order to the baseline activations; clipping to [0, 1] follows once.
        type: array
        minItems: 1
        items: {$ref: "#/$defs/operator"}
  operator:
    description: One activation operator; 'op' selects its kind and its parameter block.
    type: object
    required: [op]
    properties:
      op:
        description: Operator kind (emgsim.study.scenarios.OPERATORS).
        enum: [scale, spasticity, tremor]
    allOf:
      - if: {properties: {op: {const: scale}}, required: [op]}
        then: {$ref: "#/$defs/scale"}
      - if: {properties: {op: {const: spasticity}}, required: [op]}
        then: {$ref: "#/$defs/spasticity"}
      - if: {properties: {op: {const: tremor}}, required: [op]}
        then: {$ref: "#/$defs/tremor"}
  scale:
    description: "a_out = factor * a for the listed muscles (weakness §2.4.1, co-activation §2.4.2)."
    type: object
    additionalProperties: false
    required: [op, muscles, factor]
    properties:
      op: {const: scale}
      muscles: {$ref: "#/$defs/muscle_list"}
      factor:
        description: >-
          Dimensionless multiplier (0.8 = -20 %, 1.2 = +20 %). At most 5: a larger value is almost surely a
          percentage typed as a factor.
        type: number
        minimum: 0
        maximum: 5
  spasticity:
    description: >-
      a_out = tonic_level + (1 - tonic_level) * phasic_gain * (mean(a) + modulation_depth * (a - mean(a))),
      mean over the cycle, for the listed muscles (paper §2.4.3; parameter values are ours, the paper gives none).
    type: object
    additionalProperties: false
    required: [op, muscles, tonic_level, phasic_gain, modulation_depth]
    properties:
      op: {const: spasticity}
      muscles: {$ref: "#/$defs/muscle_list"}
      tonic_level:
        description: Tonic (basal) activation added throughout the cycle, normalised activation units [0, 1).
        type: number
        minimum: 0
        exclusiveMaximum: 1
      phasic_gain:
        description: Gain (>= 1, dimensionless) on the movement-related drive ("enhanced phasic activation").
        type: number
        minimum: 1
        maximum: 5
      modulation_depth:
        description: >-
          Fraction [0, 1] of the baseline's within-cycle modulation (deviation from the cycle mean) that is kept
          ("reduced modulation"); 1 keeps it, 0 flattens the envelope to its mean.
        type: number
        minimum: 0
        maximum: 1
  tremor:
    description: >-
      a_out = a * (1 + amplitude * w(phase) * sin(2 pi frequency_hz t + phase_deg)), per listed muscle, with w a
      raised-cosine window over the episodes (paper §2.4.4).
    type: object
    additionalProperties: false
    required: [op, phase_deg, amplitude, frequency_hz, windows_pct, edge_width_pct]
    properties:
      op: {const: tremor}
      phase_deg:
        description: >-
          Muscles the tremor acts on, each with the phase (deg) of its oscillation relative to the cycle onset;
          the antagonist is 180 deg from the agonists (paper §2.4.4).
        type: object
        minProperties: 1
        propertyNames: {$ref: "#/$defs/muscle"}
        additionalProperties:
          type: number
          minimum: -360
          maximum: 360
      amplitude:
        description: >-
          Modulation amplitude relative to the baseline activation (0.2 = 20 %, paper §2.4.4). At most 1, so
          the modulated activation is never negative.
        type: number
        minimum: 0
        maximum: 1
      frequency_hz:
        description: Tremor frequency (Hz), within the pathological tremor band 4-12 Hz (paper §2.4.4, [17,18]).
        type: number
        minimum: 4
        maximum: 12
      windows_pct:
        description: >-
          Tremor episodes as [start, end] in % of the movement cycle (start < end). Episodes that touch or
          overlap are merged into one continuous episode before the edges are applied.
        type: array
        minItems: 1
        items:
          type: array
          minItems: 2
          maxItems: 2
          items: {type: number, minimum: 0, maximum: 100}
      edge_width_pct:
        description: >-
          Width (% of the cycle) of the raised-cosine on/off ramp inside each (merged) episode; at most half
          the shortest merged episode.
        type: number
        exclusiveMinimum: 0
        maximum: 50
