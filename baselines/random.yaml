# Non-learning reference: uniformly random actions, reseeded per evaluation episode.
name: random
description: Uniformly random actions (reference floor, no learning).
algo: random
reward: base
constraint: none
multiplier: null
hyperparameters: {}
