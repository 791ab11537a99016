# The on-policy reference of every safe-RL suite: SB3 PPO on r - lambda . c, the multipliers
# updated by projected dual ascent after every rollout (constant within one).
name: ppo_lag
description: PPO-Lagrangian (projected dual ascent per rollout).
algo: ppo
reward: base
constraint: lagrangian
# The same constrained costs as tqc_lag and tqc_pid: cube pressing, with which every grasp the
# tqc runs found began, is left unconstrained (see baselines/tqc_lag.yaml; not probed with PPO).
multiplier:
  {init: 0.0, lr: 0.05, kp: 0.0, kd: 0.0, max_value: 50.0, window_episodes: 10,
   unconstrained_costs: [cube_collision]}
hyperparameters:
  learning_rate: 0.0003
  n_steps: 2048
  batch_size: 64
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [256, 256]}
