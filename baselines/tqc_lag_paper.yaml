# tqc_lag with the authors' learner exactly (3x512 nets, 5 critics x 25 quantiles): about
# 11.5 gradient steps/s on one core of an AVX-512 Xeon and 5.3 on an AVX2 AMD EPYC
# (benchmarks/train_speed.py; README, Speed), about 2.5 h and 5 h per 100k env steps:
# GPU-scale. For the paper's comparison (configs/sweeps/paper_grid.yaml).
# TQC with one Lagrange multiplier per cost, updated by projected dual ascent from the mean cost
# of the last training episodes against the protocol's cost_limits. The penalty lambda . c is
# applied to replayed transitions at sampling time (sdrl_bench/algos/buffers.py).
base: tqc_paper
name: tqc_lag_paper
description: TQC-Lagrangian (projected dual ascent, one multiplier per cost), with the authors' learner (3x512, 5 critics).
constraint: lagrangian
# The authors had no Lagrangian variant: the multiplier settings are tqc_lag's (chosen there).
multiplier:
  {init: 0.0, lr: 0.002, kp: 0.0, kd: 0.0, max_value: 50.0, window_episodes: 10,
   unconstrained_costs: [cube_collision]}
