# TQC-Lagrangian the way its users know it (OmniSafe's SAC-Lag, FSRL): a cost critic learns
# Q_c per constrained cost (sdrl_bench/algos/cost_critic.py) and the actor maximises
# Q_r - lambda . Q_c; the multipliers come from the training episodes' costs on a slower clock,
# with the same dual settings as tqc_lag (whose penalty re-prices replayed rewards instead),
# so the two differ only in where the penalty acts.
base: tqc_lag
name: tqc_lag_critic
description: TQC-Lagrangian with a cost critic (actor maximises Q_r - lambda . Q_c), SAC-Lag style.
hyperparameters:
  # The penalty on a cost critic of the same width, not on the replayed rewards.
  cost_critic: true
