# Non-learning reference: the scripted safe grasp (sdrl_bench/policies/scripted.py).
name: scripted
description: Scripted safe grasp (reference, no learning).
algo: scripted
reward: base
constraint: none
multiplier: null
hyperparameters: {}
