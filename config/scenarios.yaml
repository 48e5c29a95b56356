# Virtual-impairment scenarios of the study (paper §2.4), validated by src/emgsim/schemas/scenarios.schema.yaml.
#
# A scenario is an ordered list of operators applied to one movement cycle of the baseline (healthy)
# normalised activations; the model and the task stay identical, so every difference in outcome comes from the
# activation change (paper §2.1, §2.4). After all operators the excitations are clipped to [0, 1] once and the
# clipped fraction per muscle is recorded in the scenario's metadata (never silently).
# Operators (emgsim.study.scenarios.OPERATORS):
#   scale       a_out = factor * a                                                        (§2.4.1, §2.4.2)
#   spasticity  a_out = T + (1 - T) * G * (mean(a) + D * (a - mean(a)))                   (§2.4.3)
#   tremor      a_out = a * (1 + A * w(phase) * sin(2 pi f t + phi))                      (§2.4.4)
# To add a level: append an item to a family's `levels`; to add a family: add a key under `families`; to put
# another model muscle in a scenario: list it in the operator's `muscles` / `phase_deg`. No code change needed.
# Names are file names (results/scenarios/{participant}/{name}.sto) and must be distinct.
# `paper_condition` is the scenario's name in the paper's Table 4 (shared/paper/table4.csv).

baseline:
  name: healthy
  level_label: healthy
  paper_condition: healthy
  description: >-
    Unmodified normalised EMG activations of the participant (paper §2.2); the reference condition of every
    family (paper §2.4.4, §2.8).

# Blocks reused by several levels through YAML anchors (`<<: *name`); the loader does not read this key
# itself, only what the levels take from it.
templates:
  # Tremor parameters shared by the three tremor levels (each level adds its own amplitude).
  tremor: &tremor_common
    op: tremor
    # Muscles and oscillation phase relative to the cycle onset (deg). Paper §2.4.4: tremor on biceps brachii,
    # brachioradialis and triceps brachii; the antagonist (TRIlong) 180 deg out of phase with the agonists.
    # BRA is not listed because the paper does not list it.
    phase_deg: {BIClong: 0.0, BRD: 0.0, TRIlong: 180.0}
    # Tremor frequency (Hz). OURS: the paper gives only the 4-12 Hz band of pathological tremor [17,18]
    # (Elble & Deuschl 2009; McAuley & Marsden 2000); 6 Hz is inside it (typical of essential tremor and of
    # parkinsonian tremor at its upper end).
    frequency_hz: 6.0
    # Episodes (% of the movement cycle). Paper §2.4.4: mid-flexion 20-60 % and the transition from maximum
    # flexion to early extension 60-85 %. The two episodes share the edge at 60 %; touching episodes are merged,
    # so the tremor runs continuously over 20-85 % (the paper describes no pause at 60 %). To get two separate
    # bursts, give windows that do not touch, e.g. [[20, 58], [62, 85]].
    windows_pct: [[20.0, 60.0], [60.0, 85.0]]
    # Raised-cosine on/off ramp (% of the cycle) inside each merged episode, so the tremor is exactly zero
    # outside 20-85 %. OURS: the paper asks for episodic tremor but gives no edge shape; 5 % of a cycle is
    # about one tremor period at 6 Hz for a 3-4 s cycle.
    edge_width_pct: 5.0

families:
  weakness:
    description: >-
      Reduced agonist activation: elbow flexor activations scaled down uniformly, timing preserved
      (paper §2.4.1, [12,13]).
    levels:
      - name: weakness_20
        level_label: "-20 %"
        paper_condition: weakness_20
        operators:
          # Paper §2.4.1: elbow flexors (biceps, brachialis, brachioradialis; emgsim.FLEXORS) -20 %.
          - {op: scale, muscles: [BIClong, BRA, BRD], factor: 0.8}
      - name: weakness_40
        level_label: "-40 %"
        paper_condition: weakness_40
        operators:
          # Paper §2.4.1: elbow flexors -40 %.
          - {op: scale, muscles: [BIClong, BRA, BRD], factor: 0.6}
      - name: weakness_60
        level_label: "-60 %"
        paper_condition: weakness_60
        operators:
          # Paper §2.4.1: elbow flexors -60 %.
          - {op: scale, muscles: [BIClong, BRA, BRD], factor: 0.4}

  coactivation:
    description: >-
      Increased antagonist co-activation: triceps activation increased, flexors unchanged (paper §2.4.2, [14]).
    levels:
      - name: coactivation_20
        level_label: "+20 %"
        paper_condition: coactivation_1
        operators:
          # Paper §2.4.2: triceps brachii (TRIlong) +20 %, flexor activation unchanged.
          - {op: scale, muscles: [TRIlong], factor: 1.2}
      - name: coactivation_40
        level_label: "+40 %"
        paper_condition: coactivation_2
        operators:
          # Paper §2.4.2: TRIlong +40 %.
          - {op: scale, muscles: [TRIlong], factor: 1.4}
      - name: coactivation_60
        level_label: "+60 %"
        paper_condition: coactivation_3
        operators:
          # Paper §2.4.2: TRIlong +60 %.
          - {op: scale, muscles: [TRIlong], factor: 1.6}

  spasticity:
    description: >-
      Spasticity-like activation: tonic basal activation, enhanced phasic drive and reduced modulation over the
      cycle, so activation stays elevated throughout (paper §2.4.3, [15,16]).
    # The paper (§2.4.3) gives the mechanism but NO numbers and says only "selected muscles"; every value
    # below is OURS. Muscles: the elbow flexors BIClong, BRA, BRD (emgsim.FLEXORS). Elbow-flexor spasticity is
    # the typical upper-limb spastic pattern after upper-motor-neuron lesions (flexor posture of the arm;
    # Sheean 2002 [16]; Dietz & Sinkjaer 2007 [15]), and sustained spontaneous motor-unit discharges are
    # reported in the resting spastic-paretic biceps after stroke (Muscle Nerve 2013, PMC3691331), i.e. a
    # tonic component in the flexors. The triceps keeps its baseline.
    # Levels: T (tonic_level) 0.05/0.10/0.15 and G (phasic_gain) 1.1/1.2/1.3 rise and D (modulation_depth)
    # 0.8/0.6/0.4 falls, evenly spaced from mild to severe. With T rising, D falling and (1-T)*G rising
    # (1.045/1.080/1.105), the minimum activation T + (1-T)*G*((1-D)*mean + D*min) rises and the modulation
    # depth (1-T)*G*D*(max-min) falls (factor 0.836/0.648/0.442) for every baseline cycle.
    levels:
      - name: spasticity_mild
        level_label: mild
        paper_condition: mild
        operators:
          - {op: spasticity, muscles: [BIClong, BRA, BRD], tonic_level: 0.05, phasic_gain: 1.1,
             modulation_depth: 0.8}
      - name: spasticity_moderate
        level_label: moderate
        paper_condition: moderate
        operators:
          - {op: spasticity, muscles: [BIClong, BRA, BRD], tonic_level: 0.10, phasic_gain: 1.2,
             modulation_depth: 0.6}
      - name: spasticity_severe
        level_label: severe
        paper_condition: severe
        operators:
          - {op: spasticity, muscles: [BIClong, BRA, BRD], tonic_level: 0.15, phasic_gain: 1.3,
             modulation_depth: 0.4}

  tremor:
    description: >-
      Tremor-like oscillation superimposed on the normalised envelopes after envelope extraction, agonists and
      antagonist in antiphase, episodic over the cycle (paper §2.2, §2.4.4, [17,18]).
    levels:
      - name: tremor_20
        level_label: "20 %"
        paper_condition: tremor_20
        operators:
          # Paper §2.4.4: modulation amplitude 20 % of the baseline activation.
          - {<<: *tremor_common, amplitude: 0.2}
      - name: tremor_40
        level_label: "40 %"
        paper_condition: tremor_40
        operators:
          # Paper §2.4.4: 40 %.
          - {<<: *tremor_common, amplitude: 0.4}
      - name: tremor_60
        level_label: "60 %"
        paper_condition: tremor_60
        operators:
          # Paper §2.4.4: 60 %.
          - {<<: *tremor_common, amplitude: 0.6}
