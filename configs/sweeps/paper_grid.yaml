# The paper's comparison on both scenarios exactly (the authors' learner, reward and budget),
# with the Lagrangian baselines, 5 seeds each. GPU-scale: about 20 core-hours per run here.
#   sdrl-bench sweep --spec configs/sweeps/paper_grid.yaml --out runs/paper_grid
algos: [tqc_paper, tqc_sd_paper, tqc_lag_paper, tqc_pid_paper]
tasks: [grasp_paper, grasp_obstacle_paper]
seeds: [0, 1, 2, 3, 4]
config: paper
retries: 1
