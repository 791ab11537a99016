# The ablation of tqc_shield_demo's shield: the shipped tqc with the same demonstrations (its
# first 5000 env steps acted by the scripted grasp plus Gaussian noise, sigma 0.3) and no
# shield. Does the shield make the demonstrations work (docs/research/grasp.md, round 5: the
# same seeding without a shield and with the earlier tqc collapsed into the table), or do the
# current tqc settings suffice? Also a probe for grasp_obstacle, where tqc alone rarely finds
# the grasp within 100k env steps and the scripted grasp clears the bar.
base: tqc
name: tqc_plus_demo
description: tqc whose first 5000 env steps are acted by the noisy scripted grasp (no shield).
demonstrations: {policy: scripted, steps: 5000, action_noise: 0.3}
