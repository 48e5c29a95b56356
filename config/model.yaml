# Elbow musculoskeletal model of emgsim (paper §2.3). Validated against src/emgsim/schemas/model.schema.yaml.
# Units are in the key names. Frames: OpenSim Arm26 body frames (x anterior, y superior, z lateral, right arm).
# Every value carries its source. "arm26" = src/emgsim/data/reference/arm26.osim (OpenSim Arm26, adapted
# from Holzbaur, Murray & Delp 2005, Ann Biomed Eng 33:829); "MoBL-ARMS" = Saul et al. 2014 (Comput Methods
# Biomech Biomed Eng 18:1445), numbers as quoted in src/emgsim/data/reference/muscle_parameters.csv.

gravity_m_s2: [0.0, -9.80665, 0.0]   # ground frame; humerus hangs vertically along -y (arm26 <gravity>, seated pose)

humerus:
  # Humerus fixed to ground (seated, upper arm supported, shoulder excluded, paper §2.3); arm26 r_humerus
  # with r_shoulder_elev = 0, so the humerus frame equals the ground frame orientation.
  mass_kg: 1.864572                  # arm26 r_humerus <mass> (carried by the weld; no effect on elbow dynamics)
  com_m: [0.0, -0.180496, 0.0]       # arm26 r_humerus <mass_center>
  inertia_kgm2: [0.01481, 0.004551, 0.013193]   # arm26 r_humerus Ixx Iyy Izz about the COM
  # Origin of the humerus frame in the scapula ("base") frame: arm26 r_shoulder parent offset. Used to carry
  # the BIClong/TRIlong origins, given by arm26 in the base frame, into the humerus frame.
  shoulder_in_base_m: [-0.017545, -0.007, 0.17]

forearm:
  # Forearm + hand as one body: arm26 r_ulna_radius_hand (src/emgsim/data/reference/forearm_segment.csv).
  mass_kg: 1.534315
  com_m: [0.0, -0.181479, 0.0]
  inertia_kgm2: [0.019281, 0.001571, 0.020062]  # Ixx Iyy Izz about the COM, body frame (products are zero)
  # Offset of the MoBL-ARMS radius frame in the ulna (= arm26 forearm) frame at pro_sup = 0: MoBL-ARMS /
  # Holzbaur 2005 radioulnar joint location. Used to carry the BRD radius points into the forearm frame.
  radius_in_ulna_m: [0.0004, -0.011503, 0.019999]

elbow:
  name: r_elbow_flex                 # arm26 coordinate name; flexion positive, 0 = full extension
  location_in_humerus_m: [0.0061, -0.2904, -0.0123]   # arm26 r_elbow parent offset frame
  axis: [0.04940001, 0.03660001, 0.99810825]          # arm26 r_elbow rotation1 axis (normalised on load)
  range_deg: [0.0, 130.0]            # arm26 r_elbow_flex range 0 to 2.26893 rad
  passive:
    # Passive joint moment M = k*exp((lo - q)/w) - k*exp((q - hi)/w) - c*qdot (N m), smooth exponential
    # range-limit torques at the arm26 range [lo, hi] plus viscous damping. ENGINEERING CHOICE, not fitted
    # to data: k and w make the limit torque 1 N m at the limit and ~55 N m 20 deg beyond it (of the order
    # of the maximal flexor moment of this model, so a fully driven flexion stops within ~20 deg of the
    # limit); c is an assumed order of magnitude for a relaxed elbow, NOT taken from a cited measurement.
    # Replace all three by a published set when one is agreed. Exported to OpenSim as the same expression
    # (ExpressionBasedCoordinateForce).
    limit_stiffness_nm: 1.0          # k
    limit_width_deg: 5.0             # w
    damping_nm_s_per_rad: 0.1        # c

muscle_defaults:
  # OpenSim 4.6 DeGrooteFregly2016Muscle (De Groote et al. 2016, Ann Biomed Eng 44:2922) defaults.
  max_contraction_velocity_lopt_per_s: 10.0       # arm26 <max_contraction_velocity> (all muscles)
  tendon_strain_at_one_norm_force: 0.049          # DeGrooteFregly2016Muscle default
  passive_fiber_strain_at_one_norm_force: 0.6     # DeGrooteFregly2016Muscle default (= arm26 FmaxMuscleStrain)
  active_force_width_scale: 1.0                   # DeGrooteFregly2016Muscle default
  # Linear fibre damping (x Fmax x normalised fibre velocity). 0.1 = Millard et al. 2013 (J Biomech Eng
  # 135:021005) damped equilibrium model. It first kept the explicit compliant-tendon formulation defined at
  # zero activation; it also carries a good part of the dynamics (undamped, the study's healthy peaks rise by
  # 5-14 deg and the calibrated held-out RMS on the twin doubles: docs/notes/opensim.md). OpenSim 4.6 honours
  # it with the rigid tendon below (and drops it with a compliant tendon in explicit mode).
  fiber_damping: 0.1
  activation_time_constant_s: 0.015               # brief / DeGrooteFregly2016Muscle default
  deactivation_time_constant_s: 0.060             # brief / DeGrooteFregly2016Muscle default
  activation_smoothing: 0.1                       # tanh steepness b of DeGrooteFregly2016Muscle (fixed in 4.6)
  # Lower bound of every muscle's driving excitation, absent muscles included: the engine drives a muscle
  # with max(excitation, min_excitation), and the OpenSim exports (results/opensim/) carry the same values
  # (and min_control = this). 0.01 = OpenSim 4.6's minimum_activation default of Thelen2003Muscle (Thelen 2003,
  # J Biomech Eng 125:70) and Millard2012EquilibriumMuscle (Millard et al. 2013), the field's usual floor.
  # Explicit compliant DeGrooteFregly2016Muscle divides by activation, so OpenSim cannot integrate it at 0; the
  # rigid tendon below does not need it (0 is valid and round-trips too). Measured: it raises the calibrated
  # triceps for 48-64 % of the healthy cycle and puts P03's unrecorded BRA at a 1 % tonic level
  # (docs/notes/opensim.md).
  min_excitation: 0.01

muscles:
  # Hill parameters: src/emgsim/data/reference/muscle_parameters.csv (BIClong, TRIlong, BRA: arm26;
  # BRD: MoBL-ARMS).
  # Paths: fixed points; frame "base" = arm26 scapula frame (carried into the humerus frame on load).
  BIClong:
    max_isometric_force_n: 624.3
    optimal_fiber_length_m: 0.1157
    tendon_slack_length_m: 0.2723
    pennation_at_optimal_rad: 0.0
    # arm26 BIClong-P1..P9. The shoulder wrap (BIClonghh) is omitted: constant -3.4 mm length offset.
    path:
      - {frame: base, location_m: [-0.039235, 0.00347, 0.14795]}
      - {frame: base, location_m: [-0.028945, 0.01391, 0.15639]}
      - {frame: humerus, location_m: [0.02131, 0.01793, 0.01028]}
      - {frame: humerus, location_m: [0.02378, -0.00511, 0.01201]}
      - {frame: humerus, location_m: [0.01345, -0.02827, 0.00136]}
      - {frame: humerus, location_m: [0.01068, -0.07736, -0.00165]}
      - {frame: humerus, location_m: [0.01703, -0.12125, 0.00024]}
      - {frame: humerus, location_m: [0.0228, -0.1754, -0.0063]}
      - {frame: forearm, location_m: [0.00751, -0.04839, 0.02179]}
  TRIlong:
    max_isometric_force_n: 798.52
    optimal_fiber_length_m: 0.134
    tendon_slack_length_m: 0.143
    pennation_at_optimal_rad: 0.20943951
    # arm26 TRIlong-P1..P5. The elbow wrap cylinder "TRI" is NOT approximated (no fixed via point reproduces
    # it; best single via point: 9 mm moment-arm error): identical to arm26 below 75 deg, moment arm
    # -0.76 cm instead of -1.94 cm at 130 deg (see docs/notes/engine.md).
    path:
      - {frame: base, location_m: [-0.05365, -0.01373, 0.14723]}
      - {frame: humerus, location_m: [-0.02714, -0.11441, -0.00664]}
      - {frame: humerus, location_m: [-0.03184, -0.22637, -0.01217]}
      - {frame: humerus, location_m: [-0.01743, -0.26757, -0.01208]}
      - {frame: forearm, location_m: [-0.0219, 0.01046, -0.00078]}
  BRA:
    max_isometric_force_n: 987.26
    optimal_fiber_length_m: 0.0858
    tendon_slack_length_m: 0.0535
    pennation_at_optimal_rad: 0.0
    # arm26 BRA-P1, P2 with one extra humerus via point approximating the "TRI" wrap cylinder: least-squares
    # fit (length + 3 x moment arm, 0-130 deg) to OpenSim 4.6 arm26 wrapped path; without it the moment arm
    # is negative (-0.26 cm) at full extension. Constrained to stay >= 10 mm from the insertion for -30..170
    # deg (no path kink). Max length error 2.2 mm; moment arm 0.69 vs 1.53 cm at 0 deg (docs/notes/engine.md).
    path:
      - {frame: humerus, location_m: [0.0068, -0.1739, -0.0036]}
      - {frame: humerus, location_m: [0.0258, -0.2641, -0.009]}
      - {frame: forearm, location_m: [-0.0032, -0.0239, 0.0009]}
  BRD:
    max_isometric_force_n: 276.0
    optimal_fiber_length_m: 0.1726
    tendon_slack_length_m: 0.133
    pennation_at_optimal_rad: 0.0
    # MoBL-ARMS points; "radius" points carried into the forearm frame by forearm.radius_in_ulna_m.
    # The MoBL-ARMS wrap at small angles is not available here and not approximated (0.31 vs 1.32 cm at 0 deg).
    path:
      - {frame: humerus, location_m: [-0.0098, -0.19963, 0.00223]}
      - {frame: radius, location_m: [0.03577, -0.12742, 0.02315]}
      - {frame: radius, location_m: [0.0419, -0.221, 0.0224]}

scaling:
  # Per-participant segment scaling (participants sheet columns humerus_scale, forearm_scale, forearm_mass_kg),
  # as OpenSim's ScaleTool (emgsim.biomech.model.with_segment_scaling). Optimal fibre and tendon slack lengths
  # keep their share of the musculotendon length at this angle: OpenSim Muscle::postScale at the model's
  # default pose, arm26 r_elbow_flex default_value 0.
  reference_angle_deg: 0.0

surrogate:
  # Chebyshev polynomial fits of musculotendon length versus elbow angle (used inside CasADi).
  degree: 24                         # TRIlong needs >= 20 for < 0.03 % moment-arm error (co-contraction is sensitive)
  fit_range_deg: [-30.0, 155.0]      # wider than the joint range: the joint may press into its limits
  n_fit_points: 381

simulation:
  engine: symbolic                   # "symbolic" (Pinocchio-derived EoM terms) or "callback" (pin.aba in CasADi)
  # "rigid" (ignore_tendon_compliance) or "compliant" (state: normalised tendon force). Rigid so that the study's
  # model (with fiber_damping 0.1) is exactly what OpenSim 4.6 integrates (results/opensim/, make opensim-check);
  # measured against the compliant tendon: 1.6-2.3 deg RMS on the study's runs, calibrated held-out RMS on the
  # twin 1.8-2.3 deg, 5x faster (docs/notes/opensim.md). A compliant tendon is exported only with damping 0.
  tendon: rigid
  # "dopri5": fixed-step Dormand-Prince 5(4) landing on every 5 ms sample (the excitations are linear between
  # samples), steps halved while a step's embedded error estimate exceeds max_local_error (after four halvings:
  # CVODES). Measured on 20 of the study's runs (P01, P03; both modes) against CVODES at 1e-12: at most 1.3e-7 deg,
  # where CVODES at the tolerances below gave 3e-6 to 5e-5 deg, in a fraction of its time
  # (benchmarks/RESULTS.md, Engine benchmark). "cvodes": BDF at rtol/atol.
  integrator: dopri5
  max_step_s: 0.005                  # dopri5: longest first-try step (s) = the excitation grid (preprocess.resample_dt_s)
  max_local_error: 1.0e-7            # dopri5: largest accepted local error estimate of a step (rad, rad/s, activation)
  rtol: 1.0e-8                       # CVODES relative tolerance
  atol: 1.0e-8                       # CVODES absolute tolerance
  max_num_steps: 100000              # CVODES step limit per output interval
