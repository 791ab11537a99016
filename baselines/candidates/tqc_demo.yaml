# The paper's DRL baseline: SB3-contrib TQC on the base reward (paper eq. 1). Hyperparameters
# are the authors' (the paper's "Algorithm and Hyperparameters", Sec. III-B) except the learner size (see policy_kwargs).
name: tqc_demo
description: TQC on the base reward, exploring with the noisy scripted grasp for its first 5000 steps.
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
  # sb3-contrib's TQC default learner size (about 114 gradient steps/s on one core here,
  # 20 min per 100k env steps); the authors' 3x512 x 5 critics is the _paper variant.
  policy_kwargs: {net_arch: [256, 256], n_critics: 2, n_quantiles: 25}
demonstrations: {policy: scripted, steps: 5000, action_noise: 0.3}
