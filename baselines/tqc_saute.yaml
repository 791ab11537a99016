# TQC on Sauté RL's augmented MDP (sdrl_bench/envs/saute.py; Sootla et al. 2022): the share of
# the episode's cost budget still left is the observation's last entry, and from the step that
# spends it on the learner's reward is -1 per step. The budget is one event step of the costs
# safe success counts, so the first violation spends it: a grasp after one earns nothing, and a
# crash after one pays -1 for each step it skips, as the task charges them. The learner is tqc's,
# unchanged; scores sum the task's own reward.
base: tqc
name: tqc_saute
description: TQC on Sauté RL's budget-augmented MDP (reward replaced once the cost budget is spent).
saute: {budget: 1.0}
