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
