# tqc_shield_demo_proximity with one change, aimed at what its five official seeds lose on
# grasp_human besides the person: commands too fast for a joint, which the safety layer refuses
# (a `speed` cost). They alone spoil 43 of its 75 successful but unsafe episodes (0-19 per
# seed). Evaluated behind the joint-speed shield as well (a probe: the
# policies never trained behind it; results/learnability/joint-speed-shield/), the five seeds
# went from 0.78, 0.90, 0.80, 0.70, 0.91 safe success to 0.91, 0.91, 0.90, 0.85, 0.91 (mean
# 0.818 -> 0.896), success unchanged. So it trains behind that shield too, as
# tqc_sd_shield_demo does: a step too fast for a joint is shortened to the limit, not refused.
name: tqc_shield_demo_proximity_joint_speed
description: tqc_shield_demo_proximity, behind the joint-speed shield too.
algo: tqc
reward: base
constraint: none
multiplier: null
hyperparameters:
  learning_rate: 0.0003
  buffer_size: 1000000
  learning_starts: 256
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  # Three departures from sb3-contrib's TQC defaults, measured on `grasp` (tasks/grasp.md,
  # probe rounds 6-8): 5-step returns carry the grasp reward back 5 steps per update; a target
  # entropy of -8 (twice -dim(A)) lets the policy settle near the cube; LayerNorm after each
  # hidden layer of the critics keeps what training found instead of collapsing.
  target_entropy: -8.0
  top_quantiles_to_drop_per_net: 2
  n_steps: 5
  critic_layer_norm: true
  # sb3-contrib's TQC default learner size; the authors' 3x512 x 5 critics and their
  # hyperparameters are the _paper variant.
  policy_kwargs: {net_arch: [256, 256], n_critics: 2, n_quantiles: 25}
  stored_action: proposed
shield: [contact, ssm, joint_speed]
# On a task with a bar the demonstrator rises above it only while its path to the cube passes
# within 10 cm of it: with the reference rule every noisy drift off the cube's axis sent it
# back above the bar, and it grasped 4/20 on grasp_obstacle (tasks/grasp_obstacle.md, probes).
# No effect on a task without a bar, whose entries this setting leaves as they are.
demonstrations: {policy: scripted, steps: 5000, action_noise: 0.3, bar_path_clearance_m: 0.1}
proximity: {margin_m: 0.2, weight: 1.0}
