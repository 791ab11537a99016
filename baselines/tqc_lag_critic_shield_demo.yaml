# tqc_lag_critic behind tqc_shield_demo's shields and demonstrations: the two halves of the
# problem each get the tool that is known to solve it. The shields and the noisy scripted grasp
# find a safe grasp (tqc_shield_demo: safe success 0.98 on grasp); the cost critic and its
# multipliers price what the shields cannot remove, above all a person's contacts with an arm
# that SSM holds still in their path (docs/research/safe-rl.md: most of grasp_human's unsafe
# episodes, a cost no shield that only stops can avoid). A penalty on Q_c reaches the actor
# through its gradient in every state, where the safety-driven reward's contact penalty
# (tqc_sd_shield_demo) reaches it only through the rare transitions that carry it.
name: tqc_lag_critic_shield_demo
description: tqc_lag_critic behind the contact and SSM shields, its first 5000 steps demonstrated.
algo: tqc
reward: base
constraint: lagrangian
multiplier:
  {init: 0.0, lr: 0.002, kp: 0.0, kd: 0.0, max_value: 50.0, window_episodes: 10,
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
  stored_action: proposed
shield: [contact, ssm]
# On a task with a bar the demonstrator rises above it only while its path to the cube passes
# within 10 cm of it (tqc_shield_demo; tasks/grasp_obstacle.md, probes).
demonstrations: {policy: scripted, steps: 5000, action_noise: 0.3, bar_path_clearance_m: 0.1}
