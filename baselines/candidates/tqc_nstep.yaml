# Learnability candidate (tasks/grasp.md, round 6): the `tqc` baseline with 5-step returns.
# One-step TD propagates the grasp reward back one step per update; the grasp sits 30-60 steps
# after the start, so 5-step targets carry it back five times as far per gradient step
# (SB3's NStepReplayBuffer maths, in our CostReplayBuffer).
name: tqc_nstep
description: TQC on the base reward with 5-step returns.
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
  target_entropy: -4.0
  top_quantiles_to_drop_per_net: 2
  n_steps: 5
  policy_kwargs: {net_arch: [256, 256], n_critics: 2, n_quantiles: 25}
