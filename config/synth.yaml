# Synthetic cohort: the stand-in for the paper's recordings, which are not public (paper "Data Availability").
# `make cohort` regenerates data/raw/ from this file (seeded, byte-identical). Not part of `make reproduce`.
# Numbers marked "paper" come from Cicenas & Daunoraviciene 2026 §2.2; the rest are our choices, made to be
# physiologically plausible for surface EMG of unloaded elbow flexion-extension, with the source named.
seed: 20260530                # RNG seed; participant i uses the stream (seed, i)
sampling_rate_hz: 2000        # paper §2.2 (Delsys Trigno, 2000 Hz)
cycles_per_trial: [8, 9]      # inclusive range of cycles per trial; issue: at least 8 self-paced cycles
participants:                 # paper §2.2: 3 males, 2 females, age 22 +- 1 years
  - {id: P01, sex: M, age_years: 22, n_trials: 3, format: csv}
  - {id: P02, sex: F, age_years: 21, n_trials: 2, format: csv}
  # P03: brachialis (a deep muscle) not recorded; EMG stored as integer counts of 1 uV (scale 0.001 mV/count)
  - {id: P03, sex: M, age_years: 23, n_trials: 3, format: tsv, absent: [BRA], emg_counts_per_mv: 1000}
  # P04: headerless ';'-separated text with CRLF line ends; goniometer in radians, mounted with reversed sign
  - {id: P04, sex: F, age_years: 22, n_trials: 2, format: delimited, angle_unit: rad, angle_sign: -1}
  - {id: P05, sex: M, age_years: 22, n_trials: 2, format: c3d}
movement:
  cycle_duration_s: 2.7       # onset-to-completion of one cycle (s); paper Table 3: peak at 1.32 s ~ half a cycle
  excursion_deg: 80.0         # flexion excursion (deg); paper Table 3: healthy peak flexion 85 deg
  start_deg: 8.0              # resting elbow angle, arm hanging (deg)
  peak_phase: 0.5             # phase of peak flexion (fraction of the cycle)
  pause_s: [0.2, 0.6]         # pause between cycles at extension (s), uniform range
  rest_s: 1.5                 # rest before the first and after the last cycle (s): baseline segments
participant_variability:      # between-participant spread (our choice)
  amplitude_log_sd: 0.12      # drive peak amplitude, log-normal sd
  gain_log_sd: 0.25           # skin/electrode gain mV per unit drive, log-normal sd
  timing_sd: 0.02             # burst timing shift, sd in cycle fractions
  duration_sd_s: 0.15         # mean cycle duration, sd (s)
  excursion_sd_deg: 8.0       # mean excursion, sd (deg)
  start_sd_deg: 3.0           # resting angle, sd (deg)
cycle_variability:            # cycle-to-cycle spread within a participant (our choice)
  amplitude_cv: 0.08
  timing_sd: 0.012            # cycle fractions
  duration_cv: 0.04
  excursion_cv: 0.05
drive:                        # hidden neural drive, fraction of maximal drive
  peak:                       # concentric burst peak for flexors, braking burst peak for triceps
    BIClong: 0.55
    BRA: 0.50
    BRD: 0.40
    TRIlong: 0.25
  eccentric_ratio: 0.35       # flexor burst while lowering the forearm, relative to the concentric burst
  tonic: 0.03                 # low tonic co-contraction of every muscle
emg:
  gain_mv:                    # EMG amplitude (RMS, mV) at full drive; surface EMG at MVC is ~0.5-2 mV
    BIClong: 1.0
    TRIlong: 0.8
    BRA: 0.6
    BRD: 0.8
  carrier_band_hz: [30, 250]  # band of the MUAP interference pattern (surface EMG power lies mostly here)
  noise_mv: 0.004             # sensor + skin noise RMS (mV)
  offset_mv: 0.01             # DC offset sd (mV)
  drift_mv: 0.03              # baseline drift amplitude (mV)
  drift_hz: [0.05, 0.3]       # drift frequency range (Hz)
  mains_hz: 50                # mains frequency (Lithuania: 50 Hz)
  mains_mv: 0.006             # mains amplitude (mV), 3rd harmonic at 0.3 of it
  artefact_probability: 0.5   # chance of a motion artefact at each movement reversal
  artefact_hz: [2.0, 8.0]     # artefact oscillation frequency (Hz): below the 20 Hz band edge
  artefact_mv: 0.08           # artefact amplitude (mV)
  crosstalk: 0.05             # fraction of a neighbouring muscle's EMG picked up (see emgsim.synth.cohort.CROSSTALK_PAIRS)
goniometer:
  noise_deg: 0.3              # goniometer noise RMS (deg)
dropouts:                     # wireless packet loss: empty EMG fields in text files
  max_per_trial: 3
  max_length_samples: 4
