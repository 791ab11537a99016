# tqc_shield whose first 5000 training steps (of the budget) act with the scripted grasp plus
# Gaussian action noise (sigma 0.3), behind the same shield; the transitions go to the replay
# buffer as usual, and from step 5000 the policy acts. Behind the shield that behaviour grasps
# 12/12 (docs/research/safe-rl.md), and the collapse into the table that undid the same seeding
# without a shield (docs/research/grasp.md, round 5) cannot happen. Found as a probe: tqc_shield
# alone does not find the grasp within 100k env steps.
base: tqc_shield
name: tqc_shield_demo
description: tqc_shield whose first 5000 env steps are acted by the noisy scripted grasp.
# On a task with a bar the demonstrator rises above it only while its path to the cube passes
# within 10 cm of it: with the reference rule every noisy drift off the cube's axis sent it
# back above the bar, and it grasped 4/20 on grasp_obstacle (tasks/grasp_obstacle.md, probes).
# No effect on a task without a bar, whose entries this setting leaves as they are.
demonstrations: {policy: scripted, steps: 5000, action_noise: 0.3, bar_path_clearance_m: 0.1}
