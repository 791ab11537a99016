# TQC with a PID Lagrangian (Stooke, Achiam, Abbeel 2020) on a cost critic: the gains and costs
# of tqc_pid, the penalty lambda . Q_c in the actor's loss as tqc_lag_critic has it
# (sdrl_bench/algos/cost_critic.py) instead of on replayed rewards.
base: tqc_pid
name: tqc_pid_critic
description: TQC with a PID Lagrangian on a cost critic (actor maximises Q_r - lambda . Q_c).
hyperparameters:
  # The penalty on a cost critic of the same width, not on the replayed rewards.
  cost_critic: true
