# The authors' budget for the normal scenario (about 790k env steps for SD-DRL in their training logs).
name: paper
description: The authors' training budget (800k env steps), evaluation as in the paper.
total_env_steps: 800000
eval_every_steps: 5000
eval_episodes: 3
final_eval_episodes: 100
eval_seed_base: 1000000
cost_limits: {collision: 0.05, obstacle: 0.5, cube_collision: 0.2, speed: 0.5, ik: 0.5, collision_velocity: 0.05}
torch_threads: 1
checkpoints_kept: 2
