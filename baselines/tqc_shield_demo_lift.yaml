# tqc_shield_demo whose demonstrator lifts the cube to 0.30 m after the grasp instead of 0.08 m,
# behind the joint-speed shield too. On grasp_human every person contact of tqc_shield_demo's
# five official policies is the hand reaching into an arm the SSM shield has stopped, 25 of 35
# after the grasp with the cube held within the person's reach heights (0.05-0.20 m); the
# scripted grasp lifting to 0.30 m has 2 such episodes of 100 against 4. The reward does not
# ask for a height once the cube is held, so the demonstrations' height is the setting aimed at
# that posture. Without the joint-speed shield the lifting learner traded the contacts for
# refused fast joint steps (two probe seeds: safe success 0.82 and 0.77; docs/research/safe-rl.md).
base: tqc_shield_demo
name: tqc_shield_demo_lift
description: tqc_shield_demo, its demonstrator lifting the cube to 0.30 m, behind the joint-speed shield too.
shield: [contact, ssm, joint_speed]
demonstrations: {lift_m: 0.3}
