# tqc_pid with the authors' learner exactly (3x512 nets, 5 critics x 25 quantiles): about
# 11.5 gradient steps/s on one core of an AVX-512 Xeon and 5.3 on an AVX2 AMD EPYC
# (benchmarks/train_speed.py; README, Speed), about 2.5 h and 5 h per 100k env steps:
# GPU-scale. For the paper's comparison (configs/sweeps/paper_grid.yaml).
# TQC with a PID Lagrangian (Stooke, Achiam, Abbeel 2020): lr is the integral gain, kp and kd
# damp the oscillation of plain dual ascent. Costs, limits and penalty as in tqc_lag: the penalty
# is applied to replayed transitions at sampling time.
base: tqc_paper
name: tqc_pid_paper
description: TQC with a PID Lagrangian (Stooke et al. 2020), with the authors' learner (3x512, 5 critics).
constraint: pid
# The authors had no Lagrangian variant: the gains are tqc_pid's (chosen there).
multiplier:
  {init: 0.0, lr: 0.002, kp: 0.1, kd: 0.1, max_value: 50.0, window_episodes: 10,
   unconstrained_costs: [cube_collision]}
