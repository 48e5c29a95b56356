# JSON Schema (draft 2020-12, written in YAML) for emgsim/data/reference/claims.yaml: the paper's claims that
# results/paper/comparison.md evaluates. emgsim.report.claims.load_claims validates against this file and then
# runs the checks a schema cannot express: the rule is a key of emgsim.report.claims.RULES, its arguments are
# exactly that rule's parameters with valid values, every condition is in emgsim/data/reference/table4.csv, every
# tolerance is a key of the config section `claims`, claim ids are unique, and numbers typed from the text
# come with a `source`.
$schema: "https://json-schema.org/draft/2020-12/schema"
$id: "emgsim/claims.schema.yaml"
title: emgsim claims of the paper
type: object
additionalProperties: false
required: [claims]
properties:
  claims:
    description: The claims, in the order of the comparison table.
    type: array
    minItems: 1
    items: {$ref: "#/$defs/claim"}
$defs:
  text:
    type: string
    minLength: 1
  claim:
    type: object
    additionalProperties: false
    required: [id, section, kind, text, paper_value, decision, rule]
    properties:
      id:
        description: Short unique id, a capital letter and a number (e.g. W2).
        type: string
        pattern: "^[A-Z][0-9]+$"
      section:
        description: The paper's section (e.g. "§3.1.1", "abstract").
        $ref: "#/$defs/text"
      kind:
        enum: [quantitative, qualitative]
      text:
        description: The claim as the paper states it (column `claim` of the comparison).
        $ref: "#/$defs/text"
      paper_value:
        description: The paper's value(s) as shown in the comparison (display only).
        $ref: "#/$defs/text"
      decision:
        description: How "reproduced" is decided, in words (column `rule` of the comparison).
        $ref: "#/$defs/text"
      rule:
        description: Name of a decision rule of emgsim.report.claims.RULES.
        type: string
        pattern: "^[a-z][a-z0-9_]*$"
      args:
        description: The rule's arguments (checked against the rule's parameters by load_claims).
        type: object
      source:
        description: Section and quote of numbers in `args` typed from the paper's text.
        $ref: "#/$defs/text"
