# The paper's comparison on both scenarios, with the Lagrangian baselines, 5 seeds each.
#   sdrl-bench sweep --spec configs/sweeps/paper_grid.yaml --out runs/paper_grid
algos: [tqc, tqc_sd, tqc_lag, tqc_pid]
tasks: [grasp, grasp_obstacle]
seeds: [0, 1, 2, 3, 4]
config: default
retries: 1
