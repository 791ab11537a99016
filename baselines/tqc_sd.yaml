# The paper's SD-DRL: TQC on the safety-shaped reward (paper eq. 2), same hyperparameters
# as tqc.
base: tqc
name: tqc_sd
description: TQC on the safety-driven reward (the paper's SD-DRL, eq. 2).
reward: sd
