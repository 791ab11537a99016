# TQC with one Lagrange multiplier per cost, updated by projected dual ascent from the mean cost
# of the last training episodes against the protocol's cost_limits. The penalty lambda . c is
# applied to replayed transitions at sampling time (sdrl_bench/algos/buffers.py).
base: tqc
name: tqc_lag
description: TQC-Lagrangian (projected dual ascent, one multiplier per cost).
constraint: lagrangian
# Multiplier settings, from the training costs of the official tqc runs on grasp v2 (seeds 0,
# 1 and 2, 100k steps): the learner hits the cube hard from its first 10k steps
# (collision_velocity 5-11 and cube_collision 8-13 steps per episode; the protocol's limits are
# 0.05 and 0.2) and finds its first grasps at 30-40k. Replayed through the dual update open loop
# (`sdrl-bench replay-multipliers leaderboard/submissions/official/grasp/tqc --baseline tqc_lag
# [--set baseline.multiplier.lr=0.05]`), the former lr 0.05 has lambda at
# 20-31 (collision_velocity) and 22-38 (cube_collision) by 10k steps and at the cap of 50 by
# 20-30k, before any grasp: every fast contact then costs 50, against about 0.1 per step of the
# distance term, so nothing draws the learner to the cube. lr 0.002 makes the dual the slow
# timescale, as primal-dual methods need: collision_velocity 0.8-1.2 at 10k, 2.6-4.0 at 30k,
# 5.8-11.1 at 100k; cube_collision 0.9-1.5, 3.4-7.5, 8.5-15.6 (open loop: an upper bound on the
# climb, since the costs of a penalised learner fall). The cap stays 50 (5-10 steps of holding
# the lifted cube); init 0: unconstrained until the costs say otherwise.
# Cube pressing (cube_collision, >= 50 N on the cube while not grasped) is not constrained: every
# grasp the tqc runs found began with 3-10 pressing steps per episode, and with its multiplier
# (0.5-1.25 over the run, limit 0.2) the official seed-0 run on grasp v2 never grasped in
# training (0/100 final, 0.10 collision-type steps per episode). The same run with that limit
# lifted (a probe, `--steps 50000 --set protocol.cost_limits.cube_collision=1000`, seed 0, the
# multiplier at 0, as this setting does) grasped in 0.8 % of its training episodes at 10-20k steps,
# 8.4 % at 30-40k, 14 % at 40-47k and 15/100 in its final evaluation at 50k. Contact with the
# object stays constrained where ISO 10218 draws the line, its speed (collision_velocity); the
# final evaluation still scores pressing against the protocol's limit.
multiplier:
  {init: 0.0, lr: 0.002, kp: 0.0, kd: 0.0, max_value: 50.0, window_episodes: 10,
   unconstrained_costs: [cube_collision]}
