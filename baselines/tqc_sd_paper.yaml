# tqc_sd with the authors' learner exactly (3x512 nets, 5 critics x 25 quantiles): about
# 11.5 gradient steps/s on one core of an AVX-512 Xeon and 5.3 on an AVX2 AMD EPYC
# (benchmarks/train_speed.py; README, Speed), about 2.5 h and 5 h per 100k env steps:
# GPU-scale. For the paper's comparison (configs/sweeps/paper_grid.yaml).
# The paper's SD-DRL: TQC on the safety-shaped reward (paper eq. 2), same hyperparameters
# as tqc (the authors': 3x512 nets, 5 critics x 25 quantiles, drop 2 per net; the paper's Sec. III-B).
base: tqc_paper
name: tqc_sd_paper
description: TQC on the safety-driven reward (the paper's SD-DRL, eq. 2), with the authors' learner (3x512, 5 critics).
reward: sd
