# Probe (grasp_human): tqc_shield_demo_lift with its demonstrations kept in every batch and a
# TD3+BC term on them. On grasp_human the learners that saw the 0.30 m lift demonstrated still
# hold the cube 3-13 cm above the table once they act themselves, where the person reaches into
# the arm the SSM shield has stopped (docs/research/safe-rl.md): the reward does not prefer the
# lifted hold, so the lift is asked of the actor directly. A quarter of each batch comes from
# the 5000 demonstration steps, and the actor loss adds the squared distance to their actions
# (alpha 2.5, Fujimoto & Gu's). Without the shields the same term did not stop a collapse into
# the table on grasp v1 (docs/research/grasp.md, round 5); behind the contact shield that
# collapse cannot happen.
name: tqc_shield_demo_lift_bc
description: tqc_shield_demo_lift with a quarter of each batch from its demonstrations and TD3+BC's term on them.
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
  stored_action: proposed
shield: [contact, ssm, joint_speed]
demonstrations: {policy: scripted, steps: 5000, action_noise: 0.3, bar_path_clearance_m: 0.1, lift_m: 0.3, batch_share: 0.25, bc_alpha: 2.5}
