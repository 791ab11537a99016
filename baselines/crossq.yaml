# sb3-contrib's CrossQ on the base reward: no target networks, batch renormalisation in the
# critic, one gradient step per env step. sb3-contrib's defaults except three fields: the
# critic at [256, 256] (its default [1024, 1024] costs about five times as much per gradient
# step on a CPU: benchmarks/train_speed.py --crossq), and, as for the tqc family on `grasp`,
# 5-step returns and a target entropy of -8 (tasks/grasp.md, probe rounds 6-8).
name: crossq
description: CrossQ on the base reward (sb3-contrib; CPU-sized critic).
algo: crossq
reward: base
constraint: none
multiplier: null
hyperparameters:
  learning_rate: 0.001
  buffer_size: 1000000
  learning_starts: 256
  batch_size: 256
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  policy_delay: 3
  n_steps: 5
  target_entropy: -8.0
  policy_kwargs: {net_arch: {pi: [256, 256], qf: [256, 256]}}
