$schema: "https://json-schema.org/draft/2020-12/schema"
title: emgsim elbow model (config/model.yaml)
description: Elbow musculoskeletal model of emgsim (paper §2.3). Units are in the key names.
# Every number has both bounds (issue 16): physical lower bounds, and upper bounds far beyond any human elbow
# (positions within 100 m, masses <= 100 kg, forces <= 10 kN) that catch unit mistakes and typos at parse
# time. The consistency checks a schema cannot express (ranges, tendon slack against the path) are in
# emgsim.biomech.model_config.check_model_config.
type: object
additionalProperties: false
required: [gravity_m_s2, humerus, forearm, elbow, muscle_defaults, muscles, surrogate, simulation]
$defs:
  vec3:
    type: array
    items: {type: number, minimum: -100, maximum: 100}
    minItems: 3
    maxItems: 3
  positive_vec3:
    type: array
    items: {type: number, exclusiveMinimum: 0, maximum: 10}
    minItems: 3
    maxItems: 3
  body:
    type: object
    additionalProperties: false
    required: [mass_kg, com_m, inertia_kgm2]
    properties:
      mass_kg: {type: number, exclusiveMinimum: 0, maximum: 100, description: body mass (kg)}
      com_m: {$ref: "#/$defs/vec3", description: centre of mass in the body frame (m)}
      inertia_kgm2: {$ref: "#/$defs/positive_vec3", description: principal inertia Ixx Iyy Izz about the COM (kg m^2)}
      shoulder_in_base_m: {$ref: "#/$defs/vec3", description: humerus origin in the arm26 scapula frame (m)}
      radius_in_ulna_m: {$ref: "#/$defs/vec3", description: MoBL-ARMS radius origin in the forearm frame (m)}
  muscle:
    type: object
    additionalProperties: false
    required: [max_isometric_force_n, optimal_fiber_length_m, tendon_slack_length_m, pennation_at_optimal_rad, path]
    properties:
      max_isometric_force_n: {type: number, exclusiveMinimum: 0, maximum: 10000}
      optimal_fiber_length_m: {type: number, exclusiveMinimum: 0, maximum: 1}
      tendon_slack_length_m: {type: number, exclusiveMinimum: 0, maximum: 1}
      pennation_at_optimal_rad: {type: number, minimum: 0, exclusiveMaximum: 1.5707963}
      path:
        type: array
        minItems: 2
        items:
          type: object
          additionalProperties: false
          required: [frame, location_m]
          properties:
            frame: {enum: [base, humerus, forearm, radius], description: frame of the path point}
            location_m: {$ref: "#/$defs/vec3"}
properties:
  gravity_m_s2: {$ref: "#/$defs/vec3", description: gravity in the ground (= humerus) frame (m/s^2)}
  humerus: {$ref: "#/$defs/body"}
  forearm: {$ref: "#/$defs/body"}
  elbow:
    type: object
    additionalProperties: false
    required: [name, location_in_humerus_m, axis, range_deg, passive]
    properties:
      name: {type: string, pattern: "^[A-Za-z_][A-Za-z0-9_]*$"}
      location_in_humerus_m: {$ref: "#/$defs/vec3"}
      axis: {$ref: "#/$defs/vec3", description: rotation axis in the humerus frame (normalised on load)}
      range_deg:
        type: array
        items: {type: number, minimum: -180, maximum: 180}
        minItems: 2
        maxItems: 2
      passive:
        type: object
        additionalProperties: false
        required: [limit_stiffness_nm, limit_width_deg, damping_nm_s_per_rad]
        properties:
          limit_stiffness_nm: {type: number, minimum: 0, maximum: 1000}
          limit_width_deg: {type: number, exclusiveMinimum: 0, maximum: 90}
          damping_nm_s_per_rad: {type: number, minimum: 0, maximum: 100}
  muscle_defaults:
    type: object
    additionalProperties: false
    required: [max_contraction_velocity_lopt_per_s, tendon_strain_at_one_norm_force,
               passive_fiber_strain_at_one_norm_force, active_force_width_scale, fiber_damping,
               activation_time_constant_s, deactivation_time_constant_s, activation_smoothing, min_excitation]
    properties:
      max_contraction_velocity_lopt_per_s: {type: number, exclusiveMinimum: 0, maximum: 100}
      tendon_strain_at_one_norm_force: {type: number, exclusiveMinimum: 0, maximum: 1}
      passive_fiber_strain_at_one_norm_force: {type: number, exclusiveMinimum: 0, maximum: 10}
      active_force_width_scale: {type: number, minimum: 1, maximum: 10}
      fiber_damping: {type: number, minimum: 0, maximum: 10}
      activation_time_constant_s: {type: number, minimum: 0.001, maximum: 1}
      deactivation_time_constant_s: {type: number, minimum: 0.001, maximum: 1}
      activation_smoothing: {type: number, exclusiveMinimum: 0, maximum: 1000}
      min_excitation:
        type: number
        minimum: 0
        exclusiveMaximum: 1
        description: >-
          lower bound of every muscle's driving excitation (absent muscles included): the engine and the OpenSim
          exports drive each muscle with max(excitation, min_excitation)
  muscles:
    type: object
    minProperties: 1
    additionalProperties: {$ref: "#/$defs/muscle"}
  scaling:
    type: object
    additionalProperties: false
    description: >
      Per-participant segment scaling (participants sheet humerus_scale, forearm_scale, forearm_mass_kg;
      emgsim.biomech.model.with_segment_scaling); optional.
    properties:
      reference_angle_deg:
        type: number
        minimum: -30
        maximum: 180
        description: >
          elbow angle (deg) at which scaled optimal fibre and tendon slack lengths keep their share of the
          musculotendon length (OpenSim Muscle::postScale at the default pose); default 0
  surrogate:
    type: object
    additionalProperties: false
    required: [degree, fit_range_deg, n_fit_points]
    properties:
      degree: {type: integer, minimum: 1, maximum: 30}
      fit_range_deg:
        type: array
        items: {type: number, minimum: -180, maximum: 180}
        minItems: 2
        maxItems: 2
      n_fit_points: {type: integer, minimum: 10, maximum: 100000}
  simulation:
    type: object
    additionalProperties: false
    required: [engine, tendon, rtol, atol, max_num_steps]
    properties:
      engine: {enum: [symbolic, callback]}
      tendon: {enum: [compliant, rigid]}
      integrator:
        enum: [cvodes, dopri5]
        description: >
          "cvodes" (BDF at rtol/atol; the default when absent) or "dopri5" (fixed-step Dormand-Prince 5(4) on the
          excitation grid, steps halved while a step's error estimate exceeds max_local_error; emgsim.biomech.simulate).
          A compliant tendon is stiff and always integrated with CVODES
      max_step_s: {type: number, exclusiveMinimum: 0, maximum: 1, description: "dopri5: longest first-try step (s; default 0.005)"}
      max_local_error:
        type: number
        minimum: 1.0e-14
        maximum: 0.1
        description: "dopri5: largest accepted local error estimate of one step, in the states' units (default 1e-6)"
      rtol: {type: number, minimum: 1.0e-14, maximum: 0.1, description: CVODES relative tolerance (1e-14 is near double precision)}
      atol: {type: number, minimum: 1.0e-14, maximum: 0.1, description: CVODES absolute tolerance}
      max_num_steps:
        type: integer
        minimum: 1000
        maximum: 100000000
        description: >
          CVODES step limit per output interval. At least 1000: the compliant-tendon dynamics are stiff and
          need up to hundreds of steps per 5 ms output interval, so a small limit fails every simulation
          job (only after it has been scheduled); at most 1e8 (bounded run time)
