# TQC on Sauté RL's augmented MDP (sdrl_bench/envs/saute.py; Sootla et al. 2022): the share of
# the episode's cost budget still left is the observation's last entry, and from the step that
# spends it on the learner's reward is -1 per step. The budget is one event step of the costs
# safe success counts, so the first violation spends it: a grasp after one earns nothing, and a
# crash after one pays -1 for each step it skips, as the task charges them. The learner is tqc's,
# unchanged; scores sum the task's own reward.
name: tqc_saute
description: TQC on Sauté RL's budget-augmented MDP (reward replaced once the cost budget is spent).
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
saute: {budget: 1.0}
