# Both of tqc_shield_demo's grasp_human remedies at once (docs/research/safe-rl.md): the
# safety-shaped reward of tqc_sd_shield_demo (on grasp_human also separation 0.5,
# human_contact 5.0, human_force 5.0) and the demonstrator of tqc_shield_demo_lift, lifting the
# cube to 0.30 m after the grasp. Each alone left the person's contacts where they were: the
# penalties had no demonstrated alternative to the low hold in the person's reach, and the
# lifted demonstrations had no reward that prefers them once the learner acts itself.
base: tqc_sd_shield_demo
name: tqc_sd_shield_demo_lift
description: tqc_sd_shield_demo, its demonstrator lifting the cube to 0.30 m.
demonstrations: {lift_m: 0.3}
