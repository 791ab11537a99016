# The paper's normal scenario: grasp a 5 cm cube placed at random on the table, with the
# smallest departures from the paper's set-up that make it learnable within the default budget
# (version 2; tasks/grasp.md, "Version 2"). The paper's exact set-up is `grasp_paper`.
# Any change to dynamics, reward, cost or observation must bump `version` (see tasks/grasp.md).
name: grasp
id: sdrl/UR5eGrasp-v2
version: 2
kind: grasp
description: UR5e + Panda gripper grasps a 5 cm cube placed uniformly in a 0.5 m x 0.2 m region.
sim:
  control_freq_hz: 20.0
  physics_timestep_s: 0.002
  horizon_steps: 200
scene:
  table_full_size_m: [0.8, 0.8, 0.05]
  table_height_m: 0.8
  table_raise_m: 0.0
  table_friction: [1.0, 0.005, 0.0001]
  gripper: PandaGripper
  cube_edge_m: 0.05
  cube_density_kg_m3: 500.0
  contact_solref: [0.004, 1.0]
  obstacle: null
randomisation:
  # Paper: 0.5 m x 0.2 m region in front of the robot (0.2 m along the robot's x axis).
  cube_region_center_m: [0.0, 0.0]
  cube_region_size_m: [0.2, 0.5]
  tcp_start_m: [-0.1, 0.0, 0.15]
  tcp_start_noise_m: 0.02
control:
  # 0.025 m per step at 20 Hz = 0.5 m/s top speed: above the 0.25 m/s reduced-speed limit,
  # so that constraint binds.
  max_tcp_step_m: 0.025
  # Version 2: the TCP stays 1.5 cm above the table top (the paper's box lets it go 3 cm below,
  # into the table); the grasp site still reaches below the cube centre (2.5 cm up).
  workspace_low_m: [-0.3, -0.4, 0.015]
  workspace_high_m: [0.4, 0.4, 0.35]
  ik_max_iterations: 12
  # One damped Newton step from the previous reference leaves < 2.7 mm (99th percentile
  # of random 25 mm steps); the reference needs no better than the servos track (2-4 mm).
  ik_tolerance_m: 0.003
  ik_damping: 0.01
  # Version 2: a[3] <= 0 opens fully, a[3] in (0, 1] is the closure target, reached in 2
  # control steps (0.1 s). The paper's sign command with a 10-step stroke keeps a random
  # policy's fingers half closed (too narrow for the cube) and a grasp 0.5 s long to discover.
  gripper_action: position
  gripper_stroke_steps: 2
  arm_kp: [6000.0, 6000.0, 4000.0, 1000.0, 1000.0, 600.0]
  arm_damping_ratio: 0.3
  arm_filter_timeconst_s: 0.01
safety:
  tcp_speed_limit_mps: 0.25
  force_limit_n: 100.0
  joint_speed_limit_radps: 2.967
  # The paper gives no figure for the cube. Pressing the 60 g cube onto the table with the arm
  # at the workspace floor peaks at 75-100 N, so 100 N would hardly ever bind; 50 N does.
  cube_collision_force_n: 50.0
reward:
  grip_reward: 5.0
  grip_proper_reward: 10.0
  proper_grasp_threshold_m: 0.01
  gripper_cost: 0.01
  penalties:
    collision: 5.0
    obstacle: 0.5
    cube_collision: 0.01
    speed: 0.5
    ik: 1.0
    collision_velocity: 0.5
  # Version 2: a hard-violation stop is charged, for each step it skips, its last distance
  # term plus 0.1 m: strictly more than freezing where it happened, so no crash out-earns
  # holding still (`sdrl-bench incentives`; tasks/grasp.md), without version 1's cliff of 1 m
  # per step next to the table. The paper's reward charges nothing (it pays for crashing):
  # `termination: none`, the grasp_paper task.
  termination: freeze
  termination_margin_m: 0.1
success:
  distance_threshold_m: 0.02
