# tqc_sd_shield_demo_lift with one change, aimed at what its five official seeds still lose on
# grasp_human: the person reaching into an arm the SSM shield has stopped while it holds the
# cube within the person's reach (0.05-0.20 m above the table; seed 0's 11 contact episodes
# all after the grasp, the TCP 0.03-0.13 m high). Its demonstrator lifts to 0.30 m, but the
# task's reward pays for a grasp wherever it is held, so the learner keeps no height. The
# learner's reward here pays for the rise (envs/hold.py): on successful steps, 2.0 times the
# cube's rise as a share of 0.30 m. Chosen before any run: 0.30 m is the demonstrator's lift,
# at which the scripted grasp halves the contacts (4 -> 2 of 100); 2.0 is a fifth of a proper
# grasp's 10 per step, so a lift that loosens the grasp never pays, and it outweighs the
# distance term of a held grasp (at most 0.02 per step) by a hundredfold.
base: tqc_sd_shield_demo_lift
name: tqc_sd_shield_demo_lift_hold
description: tqc_sd_shield_demo_lift whose reward pays for holding the cube high.
hold: {height_m: 0.3, weight: 2.0}
