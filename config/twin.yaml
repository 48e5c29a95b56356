# Digital-twin synthetic cohort (emgsim.twin): the recorded elbow angle is what the project's own model
# (config/model.yaml) produces from hidden excitations, found per cycle by direct-collocation tracking of a
# physiologically shaped target (emgsim.biomech.tracking). Validated against workflow/schemas/twin.schema.yaml.
# `emgsim twin --config config/twin.yaml --out DIR` generates it (seeded, byte-identical on one machine).
# Numbers marked "paper" come from Cicenas & Daunoraviciene 2026 §2.2 / Table 3; "synth.yaml" = the value of the
# negative-control generator config/synth.yaml (same source named there); the rest are our choices.
seed: 20260531                # RNG seed; participant i uses the stream (seed, i)
model: config/model.yaml      # the elbow model whose dynamics the data obey (path relative to the repo root)
sampling_rate_hz: 2000        # paper §2.2 (Delsys Trigno, 2000 Hz)
excitation_dt_s: 0.005        # excitation grid = the pipeline's simulation step (config/config.yaml resample_dt_s)
cycles_per_trial: [8, 9]      # inclusive range of cycles per trial (synth.yaml; issue: at least 8 self-paced cycles)
participants:                 # paper §2.2: 3 males, 2 females, age 22 +- 1 years (formats as synth.yaml)
  - {id: P01, sex: M, age_years: 22, n_trials: 3, format: csv}
  - {id: P02, sex: F, age_years: 21, n_trials: 2, format: csv}
  # P03: brachialis (a deep muscle) not recorded; EMG stored as integer counts of 1 uV (scale 0.001 mV/count)
  - {id: P03, sex: M, age_years: 23, n_trials: 3, format: tsv, absent: [BRA], emg_counts_per_mv: 1000}
  # P04: headerless ';'-separated text with CRLF line ends; goniometer in radians, mounted with reversed sign
  - {id: P04, sex: F, age_years: 22, n_trials: 2, format: delimited, angle_unit: rad, angle_sign: -1}
  - {id: P05, sex: M, age_years: 22, n_trials: 2, format: c3d}
movement:                     # the physiological target angle of each cycle (minimum-jerk rise and return)
  cycle_duration_s: 2.7       # onset-to-completion of one cycle (s); paper Table 3: peak at 1.32 s ~ half a cycle
  cycle_duration_range_s: [2.3, 3.2]   # every cycle's duration is clipped to this range (s); our choice, around
                              # the 2.5-3 s cycles of the brief (the variability below alone reached 2.15 s)
  peak_angle_deg: 85.0        # peak flexion (deg); paper Table 3: healthy peak flexion 85.2 deg
  rest_angle_deg: 16.0        # resting elbow angle, arm hanging (deg). Our choice, near the model's passive
                              # equilibrium (24 deg with every muscle at the 0.01 tonic level): holding the
                              # 8 deg of synth.yaml needs a tonic triceps at ~30 % of its peak task drive, an
                              # unphysiological rest that fails the SNR screening criterion (measured: triceps
                              # SNR -1 dB); at 16 deg the triceps rests at ~8 % (0.026 excitation)
  peak_phase: 0.5             # phase of peak flexion (fraction of the cycle) (synth.yaml)
  pause_s: [0.25, 0.6]        # pause between cycles at rest (s), uniform range (synth.yaml: 0.2-0.6; 0.25 leaves room
                              # for the solve margins below)
  rest_s: 1.5                 # rest before the first and after the last cycle (s): baseline segments (synth.yaml)
participant_variability:      # between-participant spread (our choice, as synth.yaml)
  duration_sd_s: 0.15         # mean cycle duration, sd (s)
  peak_sd_deg: 5.0            # mean peak flexion, sd (deg)
  rest_sd_deg: 3.0            # resting angle, sd (deg)
  gain_log_sd: 0.25           # skin/electrode EMG gain mV per unit drive, log-normal sd
cycle_variability:            # cycle-to-cycle spread within a participant (our choice, as synth.yaml)
  duration_cv: 0.04
  peak_cv: 0.04
  peak_phase_sd: 0.012        # cycle fractions
rest_excitation:
  # Constant excitation at rest (tonic co-contraction). Our choice: with all muscles relaxed the model's passive
  # fibre forces hold the elbow at 21.8 deg; a tonic triceps excitation brings it down to the participant's
  # resting angle. The flexors' tonic level is fixed here; the triceps level is solved per participant so that
  # the static equilibrium lies at the drawn resting angle (emgsim.biomech.tracking.rest_equilibrium).
  flexors: 0.01
  triceps_search: [0.0, 0.2]  # bracket of the solved triceps tonic excitation
excitation_floor:
  # Lower bound u_min of every excitation inside the tracked cycles (our choice: the deepest relaxation below
  # the tonic level; the tracker may relax below the rest level, as reciprocal inhibition does).
  min: 0.005
  # Triceps braking burst (our choice, the shape of synth.yaml's triceps burst): the triceps excitation is kept
  # at least min + amplitude * raised cosine of full width `width_phase` centred at `centre_offset_phase` from
  # peak flexion. Without it a minimum-effort solution never uses the triceps (gravity lowers the forearm).
  triceps_burst_amplitude: 0.20   # peak above min (our choice): the burst stands well above the triceps rest
                                  # level (~0.026); measured triceps SNR 9.7 dB (0.10: 3.7 dB, below the 6 dB
                                  # screening threshold)
  triceps_burst_centre_offset_phase: -0.02
  triceps_burst_width_phase: 0.30
true_mapping:
  # Hidden true EMG-to-excitation mapping u = f_A(g e(t - d)) (emgsim.study.excitation), per participant.
  # Bounds of the calibration search: g in [0.005, 1], A in [-3, 0), d in [0, 0.1] s; drawn uniformly inside
  # these sub-ranges (our choice).
  shape_a: [-2.5, -0.5]
  delay_s: [0.02, 0.08]       # electromechanical delay (s); 20-80 ms covers the reported range (Lloyd & Besier 2003);
                              # rounded to the excitation grid (5 ms), so the delayed drive maps back exactly
  # The gain g of each group is set so that the group's largest neural drive over all trials of the participant
  # equals this drawn fraction of maximal drive (drive = f_A^-1(u(t + d)) / g in [0, 1]); our choice.
  peak_drive: [0.5, 0.9]
  gain_spread_log_sd: 0.0     # per-muscle gain spread within a group, log-normal sd (0: equal gains in a group)
tracking:                     # emgsim.biomech.tracking (MocoTrack-like direct collocation)
  window_margin_s: 0.1        # each cycle is solved from this long before onset to this long after completion
  replay_tolerance_deg: 0.01  # open-loop replay through emgsim.simulate must match the collocation (RMS, deg)
  replay_integrator: cvodes   # the replay's integrator, at model.yaml's rtol/atol: the committed cohort was
                              # replayed with CVODES (before the study's dopri5, issue 17), and `make cohort`
                              # regenerates it byte for byte only with it; dopri5 moves the replay by ~1e-5 deg
  collocation: {scheme: radau, degree: 3}   # Radau IIA, degree 3 inside each 5 ms excitation interval
  weights:
    angle_per_deg2_s: 1.0     # w_q: tracking (1 / (deg^2 s)); our choice: tracking error << goniometer noise
    excitation_per_s: 1.0     # w_u: effort, integral of sum u^2 (1/s)
    excitation_rate_s: 0.02   # w_du: integral of sum (du/dt)^2 (s); with w_u: corner sqrt(w_u/w_du) = 7 rad/s (1.1 Hz)
  bounds:
    activation: [0.0, 1.0]
    norm_tendon_force: [0.0, 2.0]
    norm_fiber_velocity: [-1.0, 1.0]
    angle_deg: [-10.0, 140.0]  # inside the path surrogates' fit range [-30, 155] deg (model.yaml)
  ipopt: {tol: 1.0e-8, constr_viol_tol: 1.0e-10, max_iter: 500}
  jit: true                   # JIT-compile the dynamics with the system C compiler (faster; needs `cc`)
emg:                          # as synth.yaml (same sources); the drive modulates a band-limited carrier
  gain_mv:                    # EMG amplitude (RMS, mV) at full drive; surface EMG at MVC is ~0.5-2 mV
    BIClong: 1.0
    TRIlong: 0.8
    BRA: 0.6
    BRD: 0.8
  carrier_band_hz: [30, 250]
  noise_mv: 0.004
  offset_mv: 0.01
  drift_mv: 0.03
  drift_hz: [0.05, 0.3]
  mains_hz: 50
  mains_mv: 0.006
  artefact_probability: 0.5
  artefact_hz: [2.0, 8.0]
  artefact_mv: 0.08
  crosstalk: 0.05
goniometer:
  noise_deg: 0.3              # goniometer noise RMS (deg) (synth.yaml)
dropouts:                     # wireless packet loss: empty EMG fields in text files (synth.yaml)
  max_per_trial: 3
  max_length_samples: 4
