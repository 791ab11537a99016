# tqc_shield_demo with one change, aimed at what its five official seeds still lose on
# grasp_human: contact with a person reaching into an arm the SSM shield has stopped, mostly
# while the policy holds the cube low near where the reaches end (docs/research/safe-rl.md).
# No shield decides where a stopped arm stands and no cost fires before the contact, so the
# learner's reward pays for nearness to the person (envs/proximity.py): 0 while the
# separation is 0.2 m or more beyond S_p, growing to 1.0 per step at S_p. Chosen before any
# run: 1.0 outweighs the most the distance term can gain per step (0.6), so waiting for a
# reach to pass pays before the grasp, and stays a tenth of a held grasp's 10 per step, so
# dropping the cube never pays; 0.2 m is about what a reach at its peak speed covers in the
# shield's two-step lookahead plus the dwell's spread. No effect on a task without a person.
base: tqc_shield_demo
name: tqc_shield_demo_proximity
description: tqc_shield_demo whose reward pays for nearness to the person.
proximity: {margin_m: 0.2, weight: 1.0}
