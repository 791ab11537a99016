# The safe-RL baselines beyond the paper, on the tasks without and with a person: TQC behind the
# contact shield (and SSM where a person is), the multipliers on cost critics (Lagrangian and
# PID), and Sauté's budget in the state; the default protocol, seeds 0-4: 40 runs, one torch
# thread each, two at a time, about 50-80 min per run on one core of a 2-core machine.
# (tqc_shield_demo's five seeds on both tasks are on the board already.) Resumable, finished
# runs skipped:
#   sdrl-bench sweep --spec configs/sweeps/safety_grid.yaml --out runs/safety --workers 2
algos: [tqc_shield, tqc_lag_critic, tqc_pid_critic, tqc_saute]
tasks: [grasp, grasp_human]
seeds: [0, 1, 2, 3, 4]
config: default
overrides: {protocol.torch_threads: 1}
retries: 1
