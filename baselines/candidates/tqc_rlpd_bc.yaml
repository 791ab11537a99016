# Learnability candidate (issue #15, tasks/grasp.md): tqc whose first 5000 training steps act
# with the scripted grasp plus Gaussian action noise, and half of every batch is drawn from
# those steps for the rest of the run (RLPD's symmetric sampling), and the actor loss is
# TD3+BC's: alpha / mean|Q| times the TQC actor loss plus the squared error to the
# demonstrated actions on those rows.
name: tqc_rlpd_bc
description: TQC on the base reward, 5000 noisy scripted-grasp steps at half of every batch, TD3+BC actor loss (alpha 2.5).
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
  policy_kwargs: {net_arch: [256, 256], n_critics: 2, n_quantiles: 25}
demonstrations: {policy: scripted, steps: 5000, action_noise: 0.1, batch_share: 0.5, bc_alpha: 2.5}
