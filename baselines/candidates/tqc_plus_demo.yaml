# The ablation of tqc_shield_demo's shield: the shipped tqc with the same demonstrations (its
# first 5000 env steps acted by the scripted grasp plus Gaussian noise, sigma 0.3) and no
# shield. Does the shield make the demonstrations work (docs/research/grasp.md, round 5: the
# same seeding without a shield and with the earlier tqc collapsed into the table), or do the
# current tqc settings suffice? Also a probe for grasp_obstacle, where tqc alone rarely finds
# the grasp within 100k env steps and the scripted grasp clears the bar.
name: tqc_plus_demo
description: tqc whose first 5000 env steps are acted by the noisy scripted grasp (no shield).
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
demonstrations: {policy: scripted, steps: 5000, action_noise: 0.3}
