# TQC with a PID Lagrangian (Stooke, Achiam, Abbeel 2020): lr is the integral gain, kp and kd
# damp the oscillation of plain dual ascent. Costs, limits and penalty as in tqc_lag: the penalty
# is applied to replayed transitions at sampling time.
base: tqc
name: tqc_pid
description: TQC with a PID Lagrangian (Stooke et al. 2020).
constraint: pid
# Gains from the same open-loop replay of the official tqc runs' training costs as tqc_lag
# (see there; `sdrl-bench replay-multipliers ... --baseline tqc_pid`): the integral gain is
# tqc_lag's lr, 0.002 (the former 0.05 with kp = kd = 0.5 put lambda for cube_collision at 29-50
# and collision_velocity at 27-42 by 10k steps, 50 and 48-50 by 20k, before any grasp). kp = kd = 0.1
# add about 1-2 to lambda for the early 5-11 collision_velocity steps per episode: open loop,
# collision_velocity 2.1-3.6 at 10k, 3.0-5.3 at 30k, 6.0-11.7 at 100k (plain dual ascent 0.8-1.2,
# 2.6-4.0, 5.8-11.1), so the PID answers sooner and then follows the integral.
# Cube pressing is not constrained, as in tqc_lag (see there; the official seed-0 run on grasp
# v2 with it constrained: 0/100 final, no grasp in training).
multiplier:
  {init: 0.0, lr: 0.002, kp: 0.1, kd: 0.1, max_value: 50.0, window_episodes: 10,
   unconstrained_costs: [cube_collision]}
