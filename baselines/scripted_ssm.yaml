# The scripted grasp behind the ISO/TS 15066 speed-and-separation-monitoring shield
# (sdrl_bench/envs/shield.py): the reference that shows the human-proxy costs are avoidable.
name: scripted_ssm
description: Scripted grasp behind an SSM safety filter (scales the TCP step down near the person, stops inside S_p).
algo: scripted
reward: base
constraint: none
multiplier: null
hyperparameters: {}
shield: ssm
