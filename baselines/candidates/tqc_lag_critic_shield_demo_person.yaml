# Candidate (a probe, not a shipped baseline): tqc_lag_critic_shield_demo with the cost critic's
# multipliers on the person's costs only, and a dual step ten times as large. The shields
# already keep the workcell costs near zero, and on grasp_human the shipped baseline's
# multipliers on speed and ik rose beside the person's, while the one on human_contact was
# still rising at 100k (0.88-1.15): a cost met in one episode in twenty needs a faster clock
# to price it within the budget (docs/research/safe-rl.md).
base: tqc_lag_critic_shield_demo
name: tqc_lag_critic_shield_demo_person
description: tqc_lag_critic_shield_demo pricing only the person's costs, on a 10x dual step.
multiplier:
  {lr: 0.02,
   unconstrained_costs: [collision, obstacle, cube_collision, speed, ik, collision_velocity]}
