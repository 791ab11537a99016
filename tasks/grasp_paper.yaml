# The paper's normal scenario exactly: `grasp` with the paper's gripper command (sign of a[3],
# a 10-step stroke), its workspace box (the TCP may go 3 cm below the table top) and its reward
# of eq. 1 / eq. 2 with nothing charged for the steps a hard-violation stop skips, which pays a
# policy for crashing (`sdrl-bench incentives`; tasks/grasp.md). For fidelity studies with the
# `paper` protocol. Its merged spec, and so its hash, is the one published for version 0.
base: grasp
name: grasp_paper
id: sdrl/UR5eGraspPaper-v0
version: 0
description: grasp with the paper's exact reward (an early hard-violation stop costs nothing).
control:
  workspace_low_m: [-0.3, -0.4, -0.03]
  gripper_action: sign
  gripper_stroke_steps: 10
reward:
  termination: none
  termination_margin_m: 0.0
