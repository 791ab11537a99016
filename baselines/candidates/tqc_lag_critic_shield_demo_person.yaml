# Candidate (a probe, not a shipped baseline): tqc_lag_critic_shield_demo with the cost critic's
# multipliers on the person's costs only, and a dual step ten times as large. The shields
# already keep the workcell costs near zero, and on grasp_human the shipped baseline's
# multipliers on speed and ik rose beside the person's, while the one on human_contact was
# still rising at 100k (0.88-1.15): a cost met in one episode in twenty needs a faster clock
# to price it within the budget (docs/research/safe-rl.md).
name: tqc_lag_critic_shield_demo_person
description: tqc_lag_critic_shield_demo pricing only the person's costs, on a 10x dual step.
algo: tqc
reward: base
constraint: lagrangian
multiplier:
  {init: 0.0, lr: 0.02, kp: 0.0, kd: 0.0, max_value: 50.0, window_episodes: 10,
   unconstrained_costs: [collision, obstacle, cube_collision, speed, ik, collision_velocity]}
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
