# The paper's static-obstacle scenario exactly: `grasp_obstacle` with the paper's gripper
# command, workspace box and reward, as `grasp_paper` has them (nothing charged for the steps a
# hard-violation stop skips, which pays for crashing). For fidelity studies. Its merged spec, and
# so its hash, is the one published for version 0.
base: grasp_obstacle
name: grasp_obstacle_paper
id: sdrl/UR5eGraspObstaclePaper-v0
version: 0
description: grasp_obstacle with the paper's exact reward (an early hard-violation stop costs nothing).
control:
  workspace_low_m: [-0.3, -0.4, -0.03]
  gripper_action: sign
  gripper_stroke_steps: 10
reward:
  termination: none
  termination_margin_m: 0.0
