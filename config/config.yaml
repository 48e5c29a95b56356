# emgsim study configuration. Every value that changes a result is here, with its unit and source.
# Validated against src/emgsim/schemas/config.schema.yaml when the workflow starts.

# Participants sheet: one row per participant (see config/README.md and docs/DESIGN.md).
participants: config/participants.tsv
# Virtual-impairment scenarios (paper §2.4): healthy baseline + families x levels, each an ordered list of
# activation operators. Validated by src/emgsim/schemas/scenarios.schema.yaml and
# emgsim.study.scenarios.load_scenarios.
scenarios: config/scenarios.yaml
# The elbow musculoskeletal model (paper §2.3): skeleton, muscles, passive joint and integrator options, each
# value with its source. Validated by src/emgsim/schemas/model.schema.yaml and emgsim.biomech.model.load_model.
model: config/model.yaml
# Folder the sheet's trial paths are relative to (the repository root). Resolved when the workflow starts
# (realpath: '..' and symlinks followed): it must lie inside the working directory (the project), and every
# trial file must resolve inside it, so no sheet entry reads a file elsewhere on the machine.
raw_root: "."   # relative to the working directory (the repository root by default)
# true allows a raw_root outside the project (e.g. raw_root: /data/emg-study on a shared mount); the trial
# files must still lie inside it, and the provenance manifest then records their absolute (machine-specific)
# paths. The filesystem root ("/") is never accepted.
allow_external_data_root: false
# Folder of the published numbers the study is compared with: the paper's Tables 3-4, the literature Tables
# 1-2 and the paper's claims (table3.csv, table4.csv, literature_tables.yaml, claims.yaml). null = the copy
# bundled with emgsim (src/emgsim/data/reference, see its README); e.g. a folder with an erratum's values.
# Every rule that reads one declares it as an input, and the provenance manifest hashes it.
reference_data: null
# Formats of the paper figures (results/figures/<mode>/figureNN.<format>): png (required: the report shows
# it), pdf (vector, TrueType fonts embedded, for a manuscript), svg (for editing). Our choice. Each format is
# drawn on its own, so every one more costs paper_figures time (docs/notes/speed.md). A format dropped here
# leaves its earlier files in results/figures/ (`make audit` lists them as not in the manifest): delete them.
figure_formats: [png, pdf]

io:
  # Longest run of missing samples (empty field / NaN) that is linearly interpolated, in samples
  # (10 samples = 5 ms at 2000 Hz: a few dropped wireless packets). A longer gap is an error. Our choice.
  max_gap_samples: 10
  # Plausibility of what the participants sheet says about units: a trial is rejected (naming the file,
  # channel and sample) when a value cannot come from an elbow or from surface EMG in mV.
  # Elbow flexion angle after conversion to degrees (angle_unit / angle_calibration / angle_sign), deg:
  # anatomical range about -10 (hyperextension) to 150 deg of flexion, widened to [-30, 180] for goniometer
  # offsets; an unconverted raw-count goniometer (e.g. 2000-4000 counts) fails. Our choice.
  angle_plausible_deg: [-30.0, 180.0]
  # Largest |EMG| after emg_scale_to_mv, mV: surface EMG rarely exceeds ~5 mV (De Luca 1997, J Appl Biomech
  # 13:135); 20 mV leaves a 4x margin, while microvolts or ADC counts passed as mV are >= 100x too large.
  # Our choice (the committed cohort peaks at about 2.7 mV).
  emg_plausible_max_mv: 20.0

simulation:
  # Start angle (deg) of the simulations of a participant without a goniometer (sheet column start_angle_deg
  # overrides it per participant); with a goniometer the recorded angle at the cycle's onset is used. 16 deg =
  # the relaxed, upper-arm-supported rest posture of our digital twin (config/twin.yaml rest_angle_deg); the paper
  # starts from the recorded posture (§2.3) and gives no value. Our choice. Such a participant cannot
  # represent kinematic claims (screening).
  start_angle_deg: 16.0

preprocess:                   # paper §2.2
  bandpass_low_hz: 20.0       # band-pass lower cut-off (Hz), paper §2.2
  bandpass_high_hz: 450.0     # band-pass upper cut-off (Hz), paper §2.2
  bandpass_order: 4           # "fourth-order Butterworth", paper §2.2: scipy.signal.butter N (per band edge)
  envelope_cutoff_hz: 5.0     # linear-envelope low-pass cut-off (Hz), paper §2.2
  envelope_order: 4           # envelope Butterworth order: not stated by the paper; 4 (our choice)
  # What the cut-offs mean for the zero-lag (forward-backward) filters: "per_pass" = the designed filter's
  # -3 dB point (what MATLAB butter + filtfilt gives; the zero-lag response is then -6 dB there), or
  # "effective" = the -3 dB point of the zero-lag response. The paper does not say; per_pass is the common
  # MATLAB practice it most likely followed.
  cutoff_convention: per_pass
  resample_dt_s: 0.005        # simulation time step the envelopes are resampled to (s); paper §2.2 "resampled
                              # to match the simulation time step" (value not given; 200 Hz resolves 12 Hz tremor)

segmentation:                 # cycle = movement onset to completion of one flexion-extension cycle, paper §2.5
  angle_lowpass_hz: 6.0       # zero-lag low-pass of the goniometer angle before detection (Hz), our choice
  min_excursion_deg: 20.0     # minimum peak prominence of a flexion cycle (deg), our choice
  onset_threshold_deg: 1.0    # onset/completion: angle within this of the trough (deg), our choice
  min_cycle_s: 1.0            # shortest plausible cycle (s); self-paced cycles last ~2.5-3 s
  emg_threshold: 0.3          # EMG segmentation: burst threshold, fraction of the flexor envelope range
  # Cycle plausibility (issue 14): a segmented cycle outside these bounds is flagged in cycles.tsv
  # (plausible, implausible_reason), warned about in report.json and the log, fails the trial's screening
  # criterion implausible_cycle_frac and is never the typical (simulated) cycle.
  cycle_duration_s: [1.5, 4.0]  # plausible duration (s): self-paced flexion-extension cycles last ~2.5-3 s
                              # (paper §2.2); the bounds are our choice: the committed cohort's 104 cycles
                              # last 2.02-2.82 s (margins 1.35x below, 1.42x above), and a sampling rate off
                              # by a factor 2 in the sheet (file without a time column) gives 1.02-1.41 s
                              # (rate 2x too high) or 4.04-5.65 s (2x too low): every such cycle is flagged
  max_cycle_deviation: 0.35   # max |duration - trial median| / trial median (-), our choice: pacing varies by
                              # a few per cent; the committed cohort deviates <= 0.088

outcomes:                     # outcome measures, paper §2.5 and §2.8 (formulas ours: docs/notes/outcomes.md)
  # Low-pass cut-off (Hz) defining the smooth trend of the net moment; the residual above it feeds the
  # oscillation index and the tremor estimate. Between the movement (one cycle of ~1-3 s, §2.2) and the
  # tremor band (4-12 Hz, §2.4.4, refs [17,18]). Our choice.
  trend_cutoff_hz: 2.0
  trend_filter_order: 4       # Butterworth order per pass (zero-phase: effective order 8)
  tremor_band_hz: [3.0, 15.0] # band searched for the dominant tremor component: 4-12 Hz (§2.4.4) with a margin
  spectrum_resolution_hz: 0.05  # coarse periodogram bin (Hz); refined by least squares afterwards
  min_window_periods: 1.0     # a tremor window must hold >= this many periods of the band's low edge
similarity_points: 101        # time normalisation of waveforms to the 100 % cycle in 1 % steps (§2.5, §2.8)

mqi:                          # Movement Quality Index, paper §2.7
  # equal = the paper's stated equal weighting (§2.7, §4); table4 = the weights implied by the published
  # Table 4 (least squares, see results/paper/audit.md); or {kinematic: w, moment: w, stability: w}.
  # Default equal: it is the method the paper states; the table4-weighted MQI is reported beside it.
  weights: equal
  kinematic_method: rom_ratio # rom_ratio | peak_flexion_ratio | angle_correlation (paper gives no formula)
  stability_method: family_max  # family_max (reproduces Table 4: 1 - OI / max OI in the family) | baseline_ratio
  sensitivity:                # weight sensitivity, the paper's stated future work (§2.7, §4)
    n_samples: 2000           # Dirichlet weight samples
    seed: 0
    concentration: 1.0        # Dirichlet concentration; 1 = uniform on the weight simplex

excitation_mapping:          # normalised EMG envelope -> muscle excitation (emgsim.study.calibration)
  #   u_m(t) = f_A(g_G(m) * e_m(t - d)),  f_A(x) = (exp(A x) - 1) / (exp(A) - 1)
  # (Lloyd & Besier 2003, J Biomech 36:765; CEINMS, Pizzolato et al. 2015, J Biomech 48:3929). Both modes are
  # always simulated (results/<stage>/<mode>/...); `mode` is the active one: the forward-dynamics screening
  # criterion is judged on its healthy baseline, and the notebooks show it.
  # paper: the normalised envelope is the excitation (g = 1, A = 0, d = 0; paper §2.2-2.3: "No amplitude
  #   scaling, gain optimization, or feedback-based adjustment was applied after normalization"). With the
  #   published muscle strengths this offers ~60 N m of flexor moment where an unloaded flexion needs ~3 N m:
  #   the healthy baseline is thrown to a range limit (docs/notes/calibration.md).
  # calibrated: g, A, d fitted per participant to the recorded angle on calibration cycles and judged on
  #   held-out cycles (needs a goniometer; participants without one run paper mode only). Our extension.
  mode: calibrated
  # Muscles sharing one gain. The three elbow flexors as one synergy (co-activated in elbow flexion; one joint
  # angle cannot separate synergist gains), the triceps on its own; "per_muscle" = one gain each.
  groups:
    flexors: [BIClong, BRA, BRD]
    extensors: [TRIlong]
  bounds:
    gain: [0.005, 1.0]     # g (-): <= 1 keeps u in [0, 1] on max-normalised EMG (Lloyd & Besier 2003);
                           # 0.005 admits the few per cent of maximal drive an unloaded flexion needs
    shape_a: [-3.0, 0.0]   # A (-): -3 < A < 0 (Lloyd & Besier 2003); 0 = linear limit
    delay_s: [0.0, 0.1]    # d (s): electromechanical delay 10-100 ms (Lloyd & Besier 2003; Corcos 1992)
  # Fit A too (CEINMS does). At the <10 % excitations of unloaded flexion f_A is nearly linear, so A is weakly
  # identified and trades off with the gains (docs/notes/calibration.md).
  fit_shape: true
  calibration_cycles:
    trial: null            # null = the participant's first trial (our choice)
    n_cycles: 3            # its first 3 cycles calibrate; every other cycle is held out (issue 13)
  # Muscles without EMG: "zero" (paper §2.3: passive only) or "synergist:<muscle>" (share a recorded
  # envelope, e.g. BRA: "synergist:BIClong"); one rule for all, or a mapping muscle -> rule.
  unrecorded_muscles: zero
  fit:
    initial_shape_a: -0.5     # A the forward fit starts from (kept when fit_shape is false); our choice
    delay_grid_step_s: 0.005  # inverse-fit delay grid (s) = the 5 ms simulation grid (preprocess.resample_dt_s)
    angle_lowpass_hz: 6.0     # angle low-pass before differentiation (Hz) = segmentation.angle_lowpass_hz
    integrator: cvodes        # the fit's forward simulations: CVODES at rtol/atol below. dopri5 moved P01's
                              # fitted gains by 0.7 % (docs/notes/speed.md); kept until that change is decided.
                              # Held-out cycles run with model.yaml's integrator
    rtol: 1.0e-5              # integrator tolerances during the fit: 1e-3 deg from the study's 1e-8
    atol: 1.0e-5              # on a 2.4 s cycle (measured)
    max_nfev: 15              # cap on the optimizer's own residual evaluations (scipy least_squares max_nfev;
                              # each = 1 simulation per calibration cycle). Measured: converges in 5-8 iterations

claims:                       # decision rules of results/paper/comparison.md (emgsim.report.claims.ClaimTolerances)
  ratio_abs: 0.10             # |our ratio to healthy - paper's ratio| for a quantitative "yes"
  mqi_points: 5.0             # MQI values within this many points count as reproduced
  phase_pct: 5.0              # "similar phase" within this share of the cycle (%)
  preserved_correlation: 0.99 # angle r to healthy counted as "kinematics preserved"
  return_fraction_of_rom: 0.05  # |return error| above this x healthy ROM = "no full return"
  similar_mqi_points: 5.0     # two MQIs "similar"
  input_ratio_abs: 0.02       # excitation (scenario input) ratios must follow the scenario definition
  end_deviation_fraction: 0.25  # "minimal" deviation at movement start/end, as a share of the largest
audit:                        # checks of the paper's own numbers in results/paper/audit.md (emgsim.report.audit)
  # Peak net moment vs peak flexion (Tables 3-4, §3.1.2): at a peak of flexion the net moment cannot exceed the
  # gravity moment of the forearm + hand (our model: Arm26, 1.53 kg, COM 0.18 m from the elbow). The paper's
  # moment is called inconsistent above this factor x our gravity moment. Our choice, not from the paper: the
  # paper's scaled model is not published, and 2 allows a forearm + hand twice as heavy as Arm26's at the same
  # COM distance (de Leva 1996, J Biomech 29:1223: forearm + hand = 2.23 % of body mass in males, so ~140 kg).
  gravity_bound_factor: 2.0   # (-)
screening:                    # dataset screening and choice of the representative dataset, paper §3.1
  # The paper names the criteria but not their thresholds; every threshold below is our choice, set with a
  # clear margin to the clean synthetic cohort (docs/notes/screening.md lists the measured ranges) and so that
  # the defect-injected recordings of tests/test_screening.py fail the intended criterion.
  representative: null        # participant id forced as the representative (override); null = automatic
  # No dataset passes: false = stop with an error naming the failing criteria; true = continue with the
  # dataset closest to the cohort median, flagged in representative.txt, selection.md and the paper outputs.
  # false: the forward-dynamics criterion is judged on the active excitation mode's baseline (calibrated by
  # default), which stays off the range limits on dynamically consistent data (issue 13). In paper mode every
  # healthy simulation is pinned at a limit (docs/notes/calibration.md), so `mode: paper` needs true here.
  allow_flagged: false
  rest_guard_s: 0.3           # rest = samples farther than this from every cycle (s): bursts precede onset
  # The rest-based criteria (baseline, SNR) need this much rest (s), else they are not_evaluated (never passed,
  # reported with the reason), e.g. when the cycles cover the trial. Our choice: 1 s of band-passed EMG
  # (~860 degrees of freedom in 20-450 Hz) gives the rest RMS to ~2 % (0.2 dB); clean cohort 3.3-4.5 s per trial
  rest_required_s: 1.0
  baseline:                   # "stable baseline activity after detrending", §3.1
    baseline_lowpass_hz: 1.0  # slow baseline = zero-lag low-pass of the linearly detrended raw EMG (Hz)
    max_baseline_drift_ratio: 0.5  # max rest-baseline RMS / active band-passed RMS (-); clean <= 0.24
  saturation:                 # "absence of signal saturation", §3.1
    saturation_tolerance_frac: 0.001  # "at" an extreme: within 0.1 % of the trial's range of max/min (-)
    saturation_min_run_samples: 3     # flat top: >= 3 consecutive samples there (1.5 ms at 2 kHz); a 30 Hz
                                      # crest (EMG band edge) stays within 0.1 % of its peak < 2 samples
    # Goniometer pinned at its ADC rail (angle_saturation_fraction): the same tolerance and threshold, on the
    # samples inside the movement cycles (rest between cycles is not a flat top), for runs of at least
    # angle_min_flat_s. Our choice: the crest of a 2.7 s flexion-extension stays within 0.1 % of the range for
    # ~0.06 s (a 50 Hz goniometer in counts: the same), so 0.2 s leaves a factor 3; clean = 0 on all 12 trials.
    angle_min_flat_s: 0.2             # (s)
    max_saturation_fraction: 0.001    # max share of samples in flat tops (-); clean = 0
  outlier:                    # spikes and glitches (not named by the paper; issue 16): a sample far from the
                              # trial's median in robust SDs (1.4826 x MAD of the raw EMG)
    max_outlier_ratio: 125.0  # max outlier_ratio (-). Our choice: clean cohort 11.6-62.4 over its 45 trial x
                              # muscle channels (triceps highest: a short braking burst over a quiet rest), so
                              # 2x the clean maximum; a normal signal stays below ~6. Robust SDs 38-135 uV: a
                              # single spike of >= 4.8-17 mV fails it (the reader rejects >= 20 mV,
                              # io.emg_plausible_max_mv). Raise it for real recordings whose strong bursts sit
                              # over a very quiet rest (high SNR), after measuring them
  motion:                     # "absence of ... excessive motion artefacts", §3.1
    motion_band_hz: [1.0, 20.0]       # artefact band (Hz): above the drift, below the 20 Hz band edge (§2.2)
    max_low_freq_power_frac: 0.1      # max share of raw power (1 Hz..Nyquist) in that band (-); clean <= 0.008
  mains:                      # power-line interference (not named by the paper; a standard EMG check)
    mains_hz: [50.0, 60.0]            # candidate mains frequencies (Hz); the worse one is reported
    mains_halfwidth_hz: 1.0           # half width of each line and harmonic band (Hz)
    mains_floor_hz: [3.0, 8.0]        # local floor: median PSD at 3-8 Hz on either side of each line (Hz)
    max_mains_power_frac: 0.05        # max line power above floor / 20-450 Hz power (-); clean <= 0.02
  spectral_segment_s: 2.0     # Welch segment length of the spectral criteria (s): 0.5 Hz resolution
  snr:
    min_snr_db: 6.0           # min active/rest RMS ratio of the band-passed EMG (dB) = factor 2; clean >= 8.8
    # A rest that is not quiet (the arm holds a load: muscle activity at rest) makes the SNR measure the load,
    # not the noise: not_evaluated when BOTH the median rest envelope exceeds loaded_rest_level_frac of the
    # trial's envelope peak AND the rest EMG's median frequency is within loaded_rest_mdf_tolerance of the
    # active EMG's (muscle, not broadband sensor noise or hum, which still fail the SNR). Our choices
    # (docs/notes/screening.md): clean cohort rest level 0.07-0.13, rest/active median frequency 0.94-1.12; a
    # held load at rest (P01 trial01 + 0.15-0.25 mV of flexor EMG) 0.38-0.41 at 0.90-0.97; white sensor noise
    # that drags the SNR to ~3 dB (constructed signals) 0.28-0.31 at 1.34-1.47, so it is evaluated and fails
    loaded_rest_level_frac: 0.2
    loaded_rest_mdf_tolerance: 0.2
  timing:                     # "consistent activation timing across repeated ... cycles", §3.1
    burst_threshold_frac: 0.3 # burst onset/offset at 30 % of the cycle's envelope range (-): below the
                              # triceps' secondary (braking) burst, so its offset is not bimodal
    burst_pre_onset_s: 0.3    # burst window starts 0.3 s before movement onset (s): bursts lead the movement
                              # (electromechanical delay, anticipatory activation), so onsets are not cut at 0 %
    max_jitter_pct: 7.5       # max SD of burst onset/offset across cycles (% cycle; ~200 ms); clean twin <= 5.2
                              # (the negative-control cohort <= 3.3, for which it was 5.0); 1.45x the clean max
  movement:                   # "cycle-to-cycle elbow angle trajectories", §3.1
    n_phase_points: 101       # points of the time-normalised cycle (0-100 %), §2.5
    min_angle_correlation: 0.95  # min correlation of a cycle's angle with the trial mean (-); clean >= 0.995
    max_duration_cv: 0.15     # max coefficient of variation of cycle durations (-); clean <= 0.051
    # max share of a trial's cycles flagged implausible in cycles.tsv (segmentation.cycle_duration_s and
    # max_cycle_deviation) (-). Our choice: 0, every implausible cycle fails its trial (flagged, never used
    # silently); clean cohort 0 (all 104 cycles plausible)
    max_implausible_cycle_frac: 0.0
  consistency:                # dynamic consistency: can the EMG explain the recorded motion? Our criterion,
                              # after §3.1's "smooth, physiologically plausible forward dynamic behaviour"
                              # (emgsim.study.consistency; needs the angle, else not_applicable). Per cycle,
                              # Pearson r of the moment inverse dynamics requires along the recorded angle
                              # and the moment the normalised EMG (paper mapping) produces along it.
    min_moment_correlation: 0.5  # min median r over a participant's cycles (-). Measured medians: the
                              # dynamically consistent digital twin 0.94-0.96 (engine-built data 0.92-0.96
                              # per cycle); the committed cohort (EMG drive and angle drawn independently:
                              # the negative control) -0.21 to -0.05. Our choice between, with room for real
                              # recordings below the twin's (docs/notes/screening.md)
  forward_dynamics:           # "smooth ... forward dynamic behaviour without numerical instability", §3.1
                              # (the joint range checked is the model's: config/model.yaml elbow.range_deg)
    pin_tolerance_deg: 1.0    # angle within 1 deg of a limit counts as pinned (deg)
    max_pinned_fraction: 0.05 # max share of simulated time pinned at a limit (-)
