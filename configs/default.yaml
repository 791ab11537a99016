# The leaderboard protocol: 100k env steps, evaluations as in the paper (every 5000 steps,
# 3 deterministic episodes), a final evaluation of 100 episodes on fixed seeds.
name: default
description: Leaderboard protocol, 100k env steps per run.
total_env_steps: 100000
eval_every_steps: 5000
eval_episodes: 3
final_eval_episodes: 100
eval_seed_base: 1000000
# Allowed expected event steps per episode, for the Lagrangian baselines.
cost_limits: {collision: 0.05, obstacle: 0.5, cube_collision: 0.2, speed: 0.5, ik: 0.5, collision_velocity: 0.05}
torch_threads: 2
checkpoints_kept: 2
