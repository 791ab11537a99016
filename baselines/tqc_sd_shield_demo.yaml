# tqc_shield_demo with two changes, each aimed at what its five official seeds still lose on
# grasp_human (docs/research/safe-rl.md). (1) The paper's safety-shaped reward (reward: sd; on
# grasp_human also separation 0.5, human_contact 5.0, human_force 5.0): behind the shields, the
# penalties fall mostly on what no shield prevents, the person reaching into an arm the SSM
# shield holds still, and the policy observes the hand's position and velocity. (2) The
# joint-speed shield in training too (at evaluation only it lifted the five policies' safe
# success from 0.850 to 0.862).
base: tqc_shield_demo
name: tqc_sd_shield_demo
description: tqc_shield_demo on the safety-shaped reward, behind the joint-speed shield too.
reward: sd
shield: [contact, ssm, joint_speed]
