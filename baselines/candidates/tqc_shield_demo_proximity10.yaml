# Candidate: tqc_shield_demo_proximity with its penalty ten times as heavy (10 per step at
# S_p, a held proper grasp's reward). With 1.0 the two official seeds' final policies pay the
# same proximity penalty per episode as tqc_shield_demo's five (23-28 against 22-34 over 30
# official episodes; results/learnability/person-contacts/proximity/): the signal did not move
# the posture. This asks whether it can at all, when staying near the person costs as much as
# a held grasp earns. A probe, not a setting tuned on the evaluation seeds.
base: tqc_shield_demo_proximity
name: tqc_shield_demo_proximity10
description: tqc_shield_demo_proximity with a proximity penalty of 10 per step at S_p.
proximity: {weight: 10.0}
