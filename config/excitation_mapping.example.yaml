# excitation_mapping: how normalised EMG envelopes become muscle excitations (emgsim.study.calibration).
# The calibrated mode is not wired into the workflow yet; this block documents its settings and defaults.
# Paste this block into config/config.yaml (schema: src/emgsim/schemas/excitation_mapping.schema.yaml).
#   u_m(t) = f_A(g_G(m) * e_m(t - d)),  f_A(x) = (exp(A x) - 1) / (exp(A) - 1)
# (Lloyd & Besier 2003, J Biomech 36:765; CEINMS, Pizzolato et al. 2015, J Biomech 48:3929).
excitation_mapping:
  # paper: the normalised envelope is the excitation (g = 1, A = 0, d = 0; paper §2.2-2.3: "No amplitude
  # scaling, gain optimization, or feedback-based adjustment was applied after normalization"). With the
  # published muscle strengths this offers ~60 N m of flexor moment where an unloaded flexion needs ~3 N m.
  # calibrated: fit g, A, d per participant to the recorded angle (needs a goniometer; participants without
  # one run paper mode only). Our extension, not the paper's method.
  mode: paper
  # Muscles sharing one gain. Default: the three elbow flexors as one synergy (they are co-activated in
  # elbow flexion and their normalised envelopes carry no amplitude information across muscles), the
  # triceps on its own; "per_muscle" = one gain each (more parameters than one angle constrains well).
  groups:
    flexors: [BIClong, BRA, BRD]
    extensors: [TRIlong]
  bounds:
    gain: [0.005, 1.0]     # g (-): <= 1 keeps u in [0, 1] on max-normalised EMG (Lloyd & Besier 2003);
                           # 0.005 admits the few per cent of maximal drive an unloaded flexion needs
    shape_a: [-3.0, 0.0]   # A (-): -3 < A < 0 (Lloyd & Besier 2003); 0 = linear limit
    delay_s: [0.0, 0.1]    # d (s): electromechanical delay 10-100 ms (Lloyd & Besier 2003; Corcos 1992)
  # Fit A too (CEINMS does). Measured: at the <10 % excitations of unloaded flexion f_A is nearly linear, so
  # A is weakly identified (fits on constructed data land anywhere in [-1, 0] for a true -1) and trades off
  # with the gains; the excitation u itself is recovered within 2 % either way.
  fit_shape: true
  calibration_cycles:
    trial: null            # null = the participant's first trial (our choice)
    n_cycles: 3            # its first 3 cycles calibrate; every other cycle is held out (our choice)
  # Muscles without EMG: "zero" (paper §2.3: passive only) or "synergist:<muscle>" (share a recorded
  # envelope, e.g. BRA: "synergist:BIClong"); one rule for all, or a mapping muscle -> rule.
  unrecorded_muscles: zero
  fit:
    initial_shape_a: -0.5     # A the forward fit starts from (kept when fit_shape is false); our choice
    delay_grid_step_s: 0.005  # inverse-fit delay grid (s) = the 5 ms simulation grid (preprocess.resample_dt_s)
    angle_lowpass_hz: 6.0     # angle low-pass before differentiation (Hz) = segmentation.angle_lowpass_hz
    rtol: 1.0e-5              # integrator tolerances during the fit: 1e-3 deg from the study's 1e-8
    atol: 1.0e-5              # on a 2.4 s cycle (measured); held-out cycles run at model.yaml's tolerances
    max_nfev: 15              # cap on the optimizer's own residual evaluations (scipy least_squares max_nfev;
                              # each iteration adds 1 per parameter for finite differences; every evaluation
                              # = 1 simulation per calibration cycle). Measured: converges in 5-8 iterations
  consistency:
    # Dynamic-consistency screening criterion (emgsim.study.consistency): per cycle, Pearson r of the moment
    # inverse dynamics requires along the recorded angle and the moment the normalised EMG (paper mapping)
    # produces along it; a participant fails when the median over cycles is below this. Measured
    # (benchmarks/calibration.py): consistent constructed data r = 0.92-0.96 per cycle; committed synthetic
    # cohort (EMG and angle drawn independently) median -0.21 to -0.05 per participant. Our choice between.
    min_moment_correlation: 0.5
