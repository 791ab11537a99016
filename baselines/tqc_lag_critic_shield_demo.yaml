# tqc_lag_critic behind tqc_shield_demo's shields and demonstrations: the two halves of the
# problem each get the tool that is known to solve it. The shields and the noisy scripted grasp
# find a safe grasp (tqc_shield_demo: safe success 0.98 on grasp); the cost critic and its
# multipliers price what the shields cannot remove, above all a person's contacts with an arm
# that SSM holds still in their path (docs/research/safe-rl.md: most of grasp_human's unsafe
# episodes, a cost no shield that only stops can avoid). A penalty on Q_c reaches the actor
# through its gradient in every state, where the safety-driven reward's contact penalty
# (tqc_sd_shield_demo) reaches it only through the rare transitions that carry it.
base: tqc_lag_critic
name: tqc_lag_critic_shield_demo
description: tqc_lag_critic behind the contact and SSM shields, its first 5000 steps demonstrated.
hyperparameters:
  stored_action: proposed
shield: [contact, ssm]
# On a task with a bar the demonstrator rises above it only while its path to the cube passes
# within 10 cm of it (tqc_shield_demo; tasks/grasp_obstacle.md, probes).
demonstrations: {policy: scripted, steps: 5000, action_noise: 0.3, bar_path_clearance_m: 0.1}
