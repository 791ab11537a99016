# tqc_shield_demo_proximity with one change, aimed at what its five official seeds lose on
# grasp_human besides the person: commands too fast for a joint, which the safety layer refuses
# (a `speed` cost). They alone spoil 43 of its 75 successful but unsafe episodes (0-19 per
# seed). Evaluated behind the joint-speed shield as well (a probe: the
# policies never trained behind it; results/learnability/joint-speed-shield/), the five seeds
# went from 0.78, 0.90, 0.80, 0.70, 0.91 safe success to 0.91, 0.91, 0.90, 0.85, 0.91 (mean
# 0.818 -> 0.896), success unchanged. So it trains behind that shield too, as
# tqc_sd_shield_demo does: a step too fast for a joint is shortened to the limit, not refused.
base: tqc_shield_demo_proximity
name: tqc_shield_demo_proximity_joint_speed
description: tqc_shield_demo_proximity, behind the joint-speed shield too.
shield: [contact, ssm, joint_speed]
