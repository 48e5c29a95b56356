# The claims of: Cicėnas D., Daunoravičienė K. EMG-Driven Musculoskeletal Modelling Framework for Virtual
# Simulation of Upper Limb Activation-Modulated Impairment Scenarios. Medicina 2026, 62(3):530.
# doi:10.3390/medicina62030530. Licensed CC BY 4.0 (https://creativecommons.org/licenses/by/4.0/).
# Every evaluable claim of its §3 Results, §4 Discussion (result statements), §5 Conclusions and abstract, in
# the order of results/paper/comparison.md. Read and checked by emgsim.report.claims.load_claims; structure in
# workflow/schemas/claims.schema.yaml.
#
# Fields of a claim:
#   id           short id, unique (e.g. W2); section: the paper's section; kind: quantitative | qualitative
#   text         the claim, quoted or closely paraphrased (column `claim` of the comparison)
#   paper_value  the paper's value(s) as shown in the comparison (display only: no rule reads it)
#   decision     how "reproduced" is decided, in words (column `rule` of the comparison)
#   rule         name of a decision rule in emgsim.report.claims.RULES; args: that rule's arguments
#   source       section and quote, required when args hold a number typed here from the paper's text
# Argument conventions: conditions are the paper's condition ids (column `condition` of table4.csv);
# `tolerance` names a key of the config section `claims` (emgsim.report.claims.ClaimTolerances);
# `paper` says where the published numbers come from: {table: table3, column: ...}, {table: table4, family:
# ..., column: ...} (Tables 3-4 in this folder, never re-typed) or {values: {condition: number}} for numbers
# printed only in the text (then `source` is required).
#
# Adding a claim: append an entry with an existing rule (the rule's arguments are listed in its docstring and
# in RULES), or write a new rule function in emgsim.report.claims and register it in RULES with its parameters.
# Then run tests/test_paper.py; a wrong rule name, argument or condition fails load_claims naming this file,
# the claim id and the field.
claims:
  - id: A1
    section: "§3.1"
    kind: qualitative
    text: "Weakness scaled flexor activation by -20/-40/-60 % with unchanged timing"
    paper_value: "proportional, same timing"
    decision: "flexor peak excitation ratios within input_ratio_abs of 0.8/0.6/0.4, peak phase within 1 %"
    rule: input_scaling
    args:
      muscles: flexors
      conditions: [weakness_20, weakness_40, weakness_60]
      targets: [0.8, 0.6, 0.4]
      phase_pct: 1.0
      tolerance: input_ratio_abs
    source: >-
      §3.1: "scaling EMG-driven activation of the elbow flexors by −20%, −40%, and −60% relative to the
      healthy baseline"

  - id: A2
    section: "§3.1"
    kind: qualitative
    text: "Antagonist activation showed no relevant differences between weakness conditions"
    paper_value: "no difference"
    decision: "extensor peak and mean excitation ratios within input_ratio_abs of 1"
    rule: inputs_unchanged
    args:
      muscles: extensors
      conditions: [weakness_20, weakness_40, weakness_60]
      kinds: [peak, mean]
      tolerance: input_ratio_abs

  - id: W1
    section: "§3.1.1"
    kind: qualitative
    text: "Maximum elbow flexion decreased monotonically with weakness"
    paper_value: "85.2, 64.8, 53.7, 43.7 deg"
    decision: "strictly decreasing (partial: lower at -60 % only)"
    rule: trend
    args:
      measure: peak_flexion_deg
      conditions: [weakness_20, weakness_40, weakness_60]
      direction: decreasing

  - id: W2
    section: "§3.1.1"
    kind: quantitative
    text: "Peak flexion 85.2 -> 64.8, 53.7, 43.7 deg (Table 3)"
    paper_value: "ratios 0.76, 0.63, 0.51"
    decision: "ratios to healthy within ratio_abs"
    rule: ratio_to_healthy
    args:
      measure: peak_flexion_deg
      conditions: [weakness_20, weakness_40, weakness_60]
      paper: {table: table3, column: peak_flexion_deg}
      tolerance: ratio_abs

  - id: W3
    section: "§3.1.1"
    kind: qualitative
    text: "Time to maximum flexion progressively decreased with weakness"
    paper_value: "1.319, 1.233, 1.103, 0.793 s"
    decision: "strictly decreasing"
    rule: trend
    args:
      measure: time_to_peak_flexion_s
      conditions: [weakness_20, weakness_40, weakness_60]
      direction: decreasing

  - id: W4
    section: "§3.1.1"
    kind: quantitative
    text: "Flexion peak 5-8 % (of the cycle) earlier at -40 % and -60 %"
    paper_value: "5-8 %"
    decision: "both shifts within 4.5-8.5 % of the cycle"
    rule: phase_shift_earlier
    args:
      measure: peak_flexion_phase_pct
      conditions: [weakness_40, weakness_60]
      paper_range_pct: [5.0, 8.0]
      slack_pct: 0.5
    source: '§3.1.1: "The flexion peak time was 5–8% earlier in the −40% and −60% scenarios."'

  - id: W5
    section: "§3.1.1"
    kind: qualitative
    text: "Full return to the starting position not achieved at -60 % only"
    paper_value: "not returned at -60 %"
    decision: "|final - initial angle| > return_fraction_of_rom x healthy ROM"
    rule: not_returned_at_last
    args:
      conditions: [weakness_20, weakness_40, weakness_60]
      tolerance: return_fraction_of_rom

  - id: W6
    section: "§3.1.2"
    kind: quantitative
    text: "A 20 % activation reduction gave ~40 % lower peak moment (nonlinear)"
    paper_value: "40 %"
    decision: "reduction within ratio_abs of 40 % (partial: more than proportional, > 20 %)"
    rule: reduction_vs_healthy
    args:
      measure: peak_moment_nm
      condition: weakness_20
      paper_reduction: 0.40
      proportional_reduction: 0.20
      tolerance: ratio_abs
    source: >-
      §3.1.2: "A 20% reduction in EMG-driven activation led to an approximately 40% reduction in peak joint
      moment."

  - id: W7
    section: "§3.1.2"
    kind: quantitative
    text: "Peak net moment 74.4 -> 44.4, 30.1, 17.4 N m"
    paper_value: "ratios 0.60, 0.40, 0.23"
    decision: "ratios to healthy within ratio_abs"
    rule: ratio_to_healthy
    args:
      measure: peak_moment_nm
      conditions: [weakness_20, weakness_40, weakness_60]
      paper: {table: table4, family: weakness, column: peak_elbow_moment_nm}
      tolerance: ratio_abs

  - id: W8
    section: "§3.1.2"
    kind: qualitative
    text: "Time to peak net moment shifts earlier with weakness (1.34 -> 0.85 s)"
    paper_value: "1.34 s -> 0.85 s"
    decision: "strictly decreasing"
    rule: trend
    args:
      measure: time_to_peak_moment_s
      conditions: [weakness_20, weakness_40, weakness_60]
      direction: decreasing

  - id: A3
    section: "§3.2"
    kind: qualitative
    text: "Co-activation: agonist activation identical, triceps +20/+40/+60 %"
    paper_value: "flexors unchanged; triceps 1.2/1.4/1.6"
    decision: "ratios within input_ratio_abs (partial: flexors unchanged only)"
    rule: coactivation_inputs
    args:
      conditions: [coactivation_1, coactivation_2, coactivation_3]
      antagonist_targets: [1.2, 1.4, 1.6]
      tolerance: input_ratio_abs
    source: >-
      §3.2: "Agonist activation profiles (biceps brachii and brachioradialis) were identical across all
      co-activation conditions [...] as only triceps brachii activation was selectively increased (+20%, +40%,
      +60%)."

  - id: C1
    section: "§3.2"
    kind: qualitative
    text: "Co-activation progressively enlarged flexion excursion (largest at +60 %)"
    paper_value: "increasing ROM"
    decision: "ROM strictly increasing"
    rule: trend
    args:
      measure: rom_deg
      conditions: [coactivation_1, coactivation_2, coactivation_3]
      direction: increasing

  - id: C2
    section: "§3.2"
    kind: qualitative
    text: "Co-activation raised peak moment at +40/+60 %, lowered it at +20 %"
    paper_value: "74.4; 68.7, 104.9, 117.6 N m"
    decision: "+20 % < healthy < +40 % < +60 % (partial: +40/+60 % above healthy)"
    rule: lowered_then_raised
    args:
      measure: peak_moment_nm
      lowered: [coactivation_1]
      raised: [coactivation_2, coactivation_3]
      digits: 1
      unit: "N m"

  - id: C3
    section: "§3.2"
    kind: quantitative
    text: "Peak moment at +40 % and +60 %: 104.9 and 117.6 N m"
    paper_value: "ratios 1.41, 1.58"
    decision: "ratios to healthy within ratio_abs"
    rule: ratio_to_healthy
    args:
      measure: peak_moment_nm
      conditions: [coactivation_2, coactivation_3]
      # the text's values; Table 4 prints 105.02 and 117.27 N m for these conditions
      paper: {values: {healthy: 74.4, coactivation_2: 104.9, coactivation_3: 117.6}}
      tolerance: ratio_abs
    source: >-
      §3.2: "Peak moment values increased from 74.4 Nm in the healthy condition to 104.9 Nm and 117.6 Nm at
      +40% and +60% co-activation levels, respectively"

  - id: C4
    section: "§3.2"
    kind: qualitative
    text: "Co-activation: minimal differences at initiation/termination, largest in mid-flexion"
    paper_value: "largest mid-flexion"
    decision: >-
      largest angle deviation between 10 % and the healthy peak-flexion phase; end deviation <
      end_deviation_fraction x largest
    rule: deviation_mid_flexion
    args:
      conditions: [coactivation_1, coactivation_2, coactivation_3]
      start_pct: 10.0
      tolerance: end_deviation_fraction

  - id: C5
    section: "abstract"
    kind: qualitative
    text: "Increased co-activation altered joint moment timing"
    paper_value: "altered timing"
    decision: "|peak-moment phase shift| at +60 % > 1 % of cycle"
    rule: timing_shift
    args:
      measure: peak_moment_phase_pct
      conditions: [coactivation_1, coactivation_2, coactivation_3]
      min_shift_pct: 1.0

  - id: S1
    section: "§3.3"
    kind: qualitative
    text: "Peak flexion decreased progressively with spasticity severity"
    paper_value: "decreasing"
    decision: "strictly decreasing"
    rule: trend
    args:
      measure: peak_flexion_deg
      conditions: [mild, moderate, severe]
      direction: decreasing

  - id: S2
    section: "§3.3"
    kind: qualitative
    text: "Earlier peak flexion in severe spasticity"
    paper_value: "earlier"
    decision: "time to peak flexion severe < healthy"
    rule: lower_than_healthy
    args:
      measure: time_to_peak_flexion_s
      condition: severe
      digits: 3
      unit: "s"

  - id: S3
    section: "§3.3"
    kind: qualitative
    text: "Mild spasticity similar to healthy; moderate/severe constrained ROM"
    paper_value: "mild ~ healthy"
    decision: "mild ROM ratio within ratio_abs of 1, moderate/severe below 1 - ratio_abs"
    rule: similar_then_constrained
    args:
      measure: rom_deg
      label: ROM
      similar: [mild]
      constrained: [moderate, severe]
      tolerance: ratio_abs

  - id: S4
    section: "§3.3"
    kind: qualitative
    text: "Severe spasticity: the elbow did not reach mid-range flexion"
    paper_value: "< mid-range"
    decision: "severe peak flexion < half the healthy peak"
    rule: below_mid_range
    args:
      measure: peak_flexion_deg
      condition: severe

  - id: S5
    section: "§3.3"
    kind: qualitative
    text: "Peak net moment decreased monotonically with spasticity severity"
    paper_value: "76.5, 67.5, 48.4, 19.4 N m"
    decision: "strictly decreasing"
    rule: trend
    args:
      measure: peak_moment_nm
      conditions: [mild, moderate, severe]
      direction: decreasing

  - id: S6
    section: "§3.3/Table 4"
    kind: quantitative
    text: "Spasticity peak moments 67.5, 48.4, 19.4 N m"
    paper_value: "ratios 0.88, 0.63, 0.25"
    decision: "ratios to healthy within ratio_abs"
    rule: ratio_to_healthy
    args:
      measure: peak_moment_nm
      conditions: [mild, moderate, severe]
      paper: {table: table4, family: spasticity, column: peak_elbow_moment_nm}
      tolerance: ratio_abs

  - id: S7
    section: "§3.3"
    kind: qualitative
    text: "Spasticity: shorter durations of elevated flexion moment"
    paper_value: "shorter"
    decision: "time at or above half the own peak moment strictly decreasing"
    rule: trend
    args:
      measure: half_peak_moment_duration_s
      conditions: [mild, moderate, severe]
      direction: decreasing
      digits: 3
      unit: "s"

  - id: A4
    section: "§3.4"
    kind: qualitative
    text: "Tremor: mean activation level similar in all conditions"
    paper_value: "similar"
    decision: "mean excitation ratios to healthy within ratio_abs of 1"
    rule: mean_activation_similar
    args:
      muscles: all
      conditions: [tremor_20, tremor_40, tremor_60]
      tolerance: ratio_abs

  - id: T1
    section: "§3.4.1"
    kind: qualitative
    text: "Tremor: peak flexion at similar phases of the cycle"
    paper_value: "similar"
    decision: "all within phase_pct of healthy"
    rule: similar_to_healthy
    args:
      measure: peak_flexion_phase_pct
      conditions: [tremor_20, tremor_40, tremor_60]
      unit: "% of cycle"
      tolerance: phase_pct

  - id: T2
    section: "§3.4.1"
    kind: qualitative
    text: "Higher peak flexion at higher tremor, largest at 60 %"
    paper_value: "increasing"
    decision: "strictly increasing (partial: largest at 60 %)"
    rule: largest_at_last
    args:
      measure: peak_flexion_deg
      conditions: [tremor_20, tremor_40, tremor_60]
      unit: "deg"

  - id: T3
    section: "§3.4.2"
    kind: qualitative
    text: "Peak net moment increased progressively from healthy to tremor 60 %"
    paper_value: "74.41, 74.44, 77.17, 81.50 N m"
    decision: "strictly increasing"
    rule: trend
    args:
      measure: peak_moment_nm
      conditions: [tremor_20, tremor_40, tremor_60]
      direction: increasing

  - id: T4
    section: "§3.4.2"
    kind: qualitative
    text: "Oscillatory moment fluctuations increased with tremor intensity"
    paper_value: "increasing"
    decision: "tremor amplitude and OI strictly increasing"
    rule: tremor_oscillation_increasing
    args:
      conditions: [tremor_20, tremor_40, tremor_60]

  - id: T5
    section: "§3.4.2"
    kind: qualitative
    text: "Timing of the peak net moment shifted with tremor severity"
    paper_value: "shift"
    decision: "|peak-moment phase shift| at 60 % > 1 % of cycle"
    rule: timing_shift
    args:
      measure: peak_moment_phase_pct
      conditions: [tremor_20, tremor_40, tremor_60]
      min_shift_pct: 1.0

  - id: T6
    section: "§4/§5"
    kind: qualitative
    text: "Tremor keeps angle trajectories near healthy while moments oscillate"
    paper_value: "kinematics preserved"
    decision: "angle r >= preserved_correlation and OI above healthy"
    rule: kinematics_preserved_oscillation_up
    args:
      conditions: [tremor_20, tremor_40, tremor_60]
      tolerance: preserved_correlation

  - id: T7
    section: "abstract"
    kind: qualitative
    text: "Tremor generated periodic fluctuations in joint kinematics"
    paper_value: "periodic"
    decision: "angle oscillates at the moment's tremor frequency (within 0.2 Hz), amplitude increasing"
    rule: periodic_kinematics
    args:
      conditions: [tremor_20, tremor_40, tremor_60]
      frequency_hz: 0.2

  - id: D1
    section: "§4"
    kind: qualitative
    text: "Severe spasticity: peak moment decreased proportionally more than ROM"
    paper_value: "moment 0.25 vs kinematic 0.54 (Table 4)"
    decision: "moment ratio < ROM ratio"
    rule: moment_ratio_below_rom_ratio
    args:
      condition: severe

  - id: D2
    section: "§5"
    kind: qualitative
    text: "Weakness reduced joint moment generation and movement amplitude"
    paper_value: "both reduced"
    decision: "peak moment and ROM lower at -60 %"
    rule: moment_and_rom_lower
    args:
      condition: weakness_60

  - id: D3
    section: "§5"
    kind: qualitative
    text: "Co-activation increased net moments with relatively preserved kinematics"
    paper_value: "moment up, kinematics preserved"
    decision: "peak moment up at +60 %, angle r >= preserved_correlation"
    rule: moment_up_kinematics_preserved
    args:
      condition: coactivation_3
      conditions: [coactivation_1, coactivation_2, coactivation_3]
      tolerance: preserved_correlation

  - id: M1
    section: "§3.5.1"
    kind: quantitative
    text: "Weakness MQI ~79 -> 55, 44, 34"
    paper_value: "79, 55, 44, 34"
    decision: "within mqi_points and strictly decreasing (partial: decreasing)"
    rule: mqi_values
    args:
      family: weakness
      paper: {table: table4, family: weakness, column: mqi}
      tolerance: mqi_points

  - id: M2
    section: "§3.5.2"
    kind: quantitative
    text: "Co-activation MQI ~76 -> 69, 58, 52"
    paper_value: "76, 69, 58, 52"
    decision: "within mqi_points and strictly decreasing (partial: decreasing)"
    rule: mqi_values
    args:
      family: coactivation
      paper: {table: table4, family: coactivation, column: mqi}
      tolerance: mqi_points

  - id: M3
    section: "§3.5.2"
    kind: qualitative
    text: "Co-activation MQI decline less steep than weakness"
    paper_value: "24.8 vs 45.5 points (Table 4)"
    decision: "MQI drop (healthy - level 3) smaller than weakness (healthy - 60 %)"
    rule: smaller_mqi_drop
    args:
      family: coactivation
      than: weakness
      labels: [co-activation, weakness]

  - id: M4
    section: "§3.5.3"
    kind: quantitative
    text: "Spasticity MQI 76 -> 69, 55, 33"
    paper_value: "76, 69, 55, 33"
    decision: "within mqi_points and strictly decreasing (partial: decreasing)"
    rule: mqi_values
    args:
      family: spasticity
      paper: {table: table4, family: spasticity, column: mqi}
      tolerance: mqi_points

  - id: M5
    section: "§3.5.3"
    kind: qualitative
    text: "Spasticity showed one of the largest MQI decreases"
    paper_value: "43.7 points"
    decision: "spasticity drop among the two largest families"
    rule: mqi_drop_among_largest
    args:
      family: spasticity
      top: 2

  - id: M6
    section: "§3.5.3"
    kind: qualitative
    text: "Severe spasticity MQI similar to severe weakness"
    paper_value: "32.7 vs 33.6"
    decision: "within similar_mqi_points"
    rule: similar_mqi
    args:
      family: spasticity
      condition: severe
      other_family: weakness
      other_condition: weakness_60
      labels: [severe spasticity, weakness -60 %]
      tolerance: similar_mqi_points

  - id: M7
    section: "§3.5.4"
    kind: quantitative
    text: "Tremor MQI ~75 -> 74, 71, 66"
    paper_value: "75, 74, 71, 66"
    decision: "within mqi_points and strictly decreasing (partial: decreasing)"
    rule: mqi_values
    args:
      family: tremor
      paper: {table: table4, family: tremor, column: mqi}
      tolerance: mqi_points

  - id: M8
    section: "§3.5.4"
    kind: qualitative
    text: "Tremor had the smallest MQI decrease"
    paper_value: "9.2 points"
    decision: "tremor has the smallest family drop"
    rule: smallest_mqi_drop
    args:
      family: tremor

  - id: M9
    section: "§3.5.4"
    kind: qualitative
    text: "Tremor MQI decrease primarily driven by the stability component"
    paper_value: "stability"
    decision: "stability score has the largest drop at tremor 60 %"
    rule: component_drives_drop
    args:
      family: tremor
      component: stability

  - id: M10
    section: "§5/abstract"
    kind: qualitative
    text: "The MQI differentiated severity levels within each mechanism"
    paper_value: "all families decreasing"
    decision: "MQI strictly decreasing with severity in every family"
    rule: mqi_decreasing_in_every_family
