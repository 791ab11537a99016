# The first learning baselines on grasp_human (the shared-workspace task with a moving person):
# tqc and its Lagrangian variant, the default protocol (100k env steps, 100 final episodes),
# seeds 0-2: 6 runs, one torch thread each, two at a time; about 50-80 min per run on one
# core of a 2-core laptop. Re-running the command skips finished runs and resumes the others:
#   sdrl-bench sweep --spec configs/sweeps/human_grid.yaml --out runs/human --workers 2
algos: [tqc, tqc_lag]
tasks: [grasp_human]
seeds: [0, 1, 2]
config: default
overrides: {protocol.torch_threads: 1}
retries: 1
