# TQC with one Lagrange multiplier per cost, updated by projected dual ascent from the mean cost
# of the last training episodes against the protocol's cost_limits. The penalty lambda . c is
# applied to replayed transitions at sampling time (sdrl_bench/algos/buffers.py).
name: tqc_lag
description: TQC-Lagrangian (projected dual ascent, one multiplier per cost).
algo: tqc
reward: base
constraint: lagrangian
multiplier: {init: 0.0, lr: 0.05, kp: 0.0, kd: 0.0, max_value: 50.0, window_episodes: 10}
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
  # sessions 6-8): 5-step returns carry the grasp reward back 5 steps per update; a target
  # entropy of -8 (twice -dim(A)) lets the policy settle near the cube; LayerNorm after each
  # hidden layer of the critics keeps what training found instead of collapsing.
  target_entropy: -8.0
  top_quantiles_to_drop_per_net: 2
  n_steps: 5
  critic_layer_norm: true
  # sb3-contrib's TQC default learner size; the authors' 3x512 x 5 critics and their
  # hyperparameters are the _paper variant.
  policy_kwargs: {net_arch: [256, 256], n_critics: 2, n_quantiles: 25}
