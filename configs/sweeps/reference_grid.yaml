# The reference grid the leaderboard ships results for: the seven baselines on both v2 tasks,
# the default protocol (100k env steps on grasp, 300k on grasp_obstacle; 100 final episodes),
# seeds 0-4: 70 runs (five seeds a side, because three cannot decide the paper's claim: an
# n = 3 bootstrap interval covers the mean far less often than it says). One torch thread per
# run, as the official entries were trained (a run-time setting, not a protocol field: the
# results are official either way). About 50 min per TQC-family run at 100k on one core of a
# 2-core machine, about 2.5 h at 300k; two at a time, resumable, finished runs skipped:
#   sdrl-bench sweep --spec configs/sweeps/reference_grid.yaml --out runs/reference --workers 2
# The board's "reference grid" table (sdrl_bench/leaderboard/coverage.py) reads this file.
algos: [tqc, tqc_sd, tqc_lag, tqc_pid, ppo_lag, scripted, random]
tasks: [grasp, grasp_obstacle]
seeds: [0, 1, 2, 3, 4]
config: default
overrides: {protocol.torch_threads: 1}
retries: 1
