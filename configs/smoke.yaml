# A quick real run: a couple of minutes on 2 CPU cores. Not comparable with published numbers.
name: smoke
description: Short smoke run (1000 env steps) to check that everything works end to end.
total_env_steps: 1000
eval_every_steps: 500
eval_episodes: 3
final_eval_episodes: 20
eval_seed_base: 1000000
cost_limits: {collision: 0.05, obstacle: 0.5, cube_collision: 0.2, speed: 0.5, ik: 0.5, collision_velocity: 0.05}
torch_threads: 1
checkpoints_kept: 2
