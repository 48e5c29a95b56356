# emgsim study configuration. Every value that changes a result is here, with its unit and source.
# Validated against workflow/schemas/config.schema.yaml when the workflow starts.

# Participants sheet: one row per participant (see config/README.md and docs/DESIGN.md).
participants: config/participants.tsv
# Virtual-impairment scenarios (paper §2.4): healthy baseline + families x levels, each an ordered list of
# activation operators. Validated by workflow/schemas/scenarios.schema.yaml and emgsim.scenarios.load_scenarios.
scenarios: config/scenarios.yaml
# Folder the sheet's trial paths are relative to (the repository root).
raw_root: "."   # relative to the working directory (the repository root by default)

io:
  # Longest run of missing samples (empty field / NaN) that is linearly interpolated, in samples
  # (10 samples = 5 ms at 2000 Hz: a few dropped wireless packets). A longer gap is an error. Our choice.
  max_gap_samples: 10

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

claims:                       # decision rules of results/paper/comparison.md (emgsim.paper.ClaimTolerances)
  ratio_abs: 0.10             # |our ratio to healthy - paper's ratio| for a quantitative "yes"
  mqi_points: 5.0             # MQI values within this many points count as reproduced
  phase_pct: 5.0              # "similar phase" within this share of the cycle (%)
  preserved_correlation: 0.99 # angle r to healthy counted as "kinematics preserved"
  return_fraction_of_rom: 0.05  # |return error| above this x healthy ROM = "no full return"
  similar_mqi_points: 5.0     # two MQIs "similar"
  input_ratio_abs: 0.02       # excitation (scenario input) ratios must follow the scenario definition
  end_deviation_fraction: 0.25  # "minimal" deviation at movement start/end, as a share of the largest
