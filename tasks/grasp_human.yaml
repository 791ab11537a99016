# Beyond the paper: `grasp` in a shared workspace. A person across the table reaches in once
# per episode (a kinematic forearm-and-hand proxy); ISO/TS 15066 speed and separation
# monitoring and power-and-force limits become costs. Figures and sources: tasks/grasp_human.md.
base: grasp
name: grasp_human
id: sdrl/UR5eGraspHuman-v3
version: 3
description: grasp while a human-arm proxy reaches into the shared workspace (ISO/TS 15066 costs).
scene:
  human:
    # Adult hand and forearm as capsules (about 95th-percentile breadths, DIN 33402-2).
    hand_radius_m: 0.045
    hand_length_m: 0.10
    forearm_radius_m: 0.04
    forearm_length_m: 0.25
    # The person stands across the table (+x), the hand starts beyond the table's far edge.
    start_x_m: [0.55, 0.65]
    start_y_m: [-0.3, 0.3]
    start_z_m: [0.15, 0.30]
    target: mixed
    target_offset_m: [0.20, 0.35]
    target_z_m: [0.05, 0.20]
    # Peak hand speed of a reach; ISO 13855's hand/arm approach speed K is 2.0 m/s (1.6 m/s
    # beyond 0.5 m): the top of the range is the standard's figure.
    peak_speed_mps: [0.5, 2.0]
    start_delay_s: [0.0, 4.0]
    dwell_s: [0.5, 2.0]
    observed: true
safety:
  ssm:
    # T_r: a safety-rated camera or scanner plus controller, 0.1 s (Marvel & Norcross 2017
    # use 0.1 s in their worked example).
    reaction_time_s: 0.1
    # UR5e: a category-1 stop from 0.5 m/s within about 0.1 m -> about 1.25 m/s^2; we state
    # 2.0 m/s^2 (configurable; the user manual's stopping tables give the real figures).
    stop_deceleration_mps2: 2.0
    # C = 0: the proxy is tracked as its whole geometry (no body part reaches past it).
    intrusion_distance_m: 0.0
    human_position_uncertainty_m: 0.02
    # The servos track the reference within 2-4 mm (tasks/grasp.md).
    robot_position_uncertainty_m: 0.005
    separation_cap_m: 1.0
    # ISO/TS 15066 Annex A, Table A.2: quasi-static force; transient = 2 x quasi-static.
    hand_force_limit_n: [140.0, 280.0]
    forearm_force_limit_n: [160.0, 320.0]
    transient_contact_s: 0.5
reward:
  penalties:
    separation: 0.5
    human_contact: 5.0
    human_force: 5.0
