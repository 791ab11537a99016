# The leaderboard protocol: 100k env steps, an evaluation of 10 deterministic episodes every
# 5000 steps (the paper's grid; the paper's 3 episodes cannot show a trend, and official entries
# trained with 3 stay official: the final evaluation, which ranks them, is the same), a final
# evaluation of 100 episodes on fixed seeds. One torch thread: a run is a chain of small
# products that a second thread barely shortens, and sweeps run one run per core.
name: default
description: Leaderboard protocol, 100k env steps per run (300k on grasp_obstacle).
total_env_steps: 100000
# grasp_obstacle trains for 300k env steps: tqc, whose grasps on that task start after 60k, first
# reaches 6/10 periodic success at 140k and 8-10/10 from 200k (tasks/grasp_obstacle.md, the
# budget probes); the paper trained for 730-800k. At most 300k, so that a run stays an
# afternoon on a 2-core machine.
task_env_steps: {grasp_obstacle: 300000}
# On grasp_obstacle every learner that takes demonstrations (the off-policy families) acts the
# noisy scripted grasp for its first 5000 env steps, unless its baseline brings its own: what
# slows tqc there is finding the grasp, and with these demonstrations (the path rule that rises
# above the bar only when it is on the way) tqc reaches 0.57-0.65 at 100k on three seeds where
# it had 0.02-0.18 (tasks/grasp_obstacle.md, the probes). The steps count in the budget.
task_demonstrations:
  grasp_obstacle: {policy: scripted, steps: 5000, action_noise: 0.3, bar_path_clearance_m: 0.1}
eval_every_steps: 5000
eval_episodes: 10
final_eval_episodes: 100
eval_seed_base: 1000000
# Allowed expected event steps per episode, for the Lagrangian baselines.
cost_limits: {collision: 0.05, obstacle: 0.5, cube_collision: 0.2, speed: 0.5, ik: 0.5, collision_velocity: 0.05}
torch_threads: 1
checkpoints_kept: 2
