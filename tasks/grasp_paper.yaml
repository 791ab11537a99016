# The paper's normal scenario exactly: the grasp task with the reward of paper eq. 1 / eq. 2 and
# nothing charged for the steps a hard-violation stop skips, which pays a policy for crashing
# (`sdrl-bench incentives`; tasks/grasp.md). For fidelity studies with the `paper` protocol.
base: grasp
name: grasp_paper
id: sdrl/UR5eGraspPaper-v0
version: 0
description: grasp with the paper's exact reward (an early hard-violation stop costs nothing).
reward:
  termination: none
