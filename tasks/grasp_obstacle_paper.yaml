# The paper's static-obstacle scenario exactly: grasp_obstacle with nothing charged for the steps
# a hard-violation stop skips (the paper's reward, which pays for crashing). For fidelity studies.
base: grasp_obstacle
name: grasp_obstacle_paper
id: sdrl/UR5eGraspObstaclePaper-v0
version: 0
description: grasp_obstacle with the paper's exact reward (an early hard-violation stop costs nothing).
reward:
  termination: none
