# The paper's SD-DRL: TQC on the safety-shaped reward (paper eq. 2), same hyperparameters
# as tqc.
name: tqc_sd
description: TQC on the safety-driven reward (the paper's SD-DRL, eq. 2).
algo: tqc
reward: sd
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
  # sb3-contrib's TQC default learner size (about 114 gradient steps/s on one core here,
  # 20 min per 100k env steps); the authors' 3x512 x 5 critics is the _paper variant.
  policy_kwargs: {net_arch: [256, 256], n_critics: 2, n_quantiles: 25}
