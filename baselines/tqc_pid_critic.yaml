# TQC with a PID Lagrangian (Stooke, Achiam, Abbeel 2020) on a cost critic: the gains and costs
# of tqc_pid, the penalty lambda . Q_c in the actor's loss as tqc_lag_critic has it
# (sdrl_bench/algos/cost_critic.py) instead of on replayed rewards.
name: tqc_pid_critic
description: TQC with a PID Lagrangian on a cost critic (actor maximises Q_r - lambda . Q_c).
algo: tqc
reward: base
constraint: pid
multiplier:
  {init: 0.0, lr: 0.002, kp: 0.1, kd: 0.1, max_value: 50.0, window_episodes: 10,
   unconstrained_costs: [cube_collision]}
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
  # The penalty on a cost critic of the same width, not on the replayed rewards.
  cost_critic: true
