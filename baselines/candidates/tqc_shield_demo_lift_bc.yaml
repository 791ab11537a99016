# Probe (grasp_human): tqc_shield_demo_lift with its demonstrations kept in every batch and a
# TD3+BC term on them. On grasp_human the learners that saw the 0.30 m lift demonstrated still
# hold the cube 3-13 cm above the table once they act themselves, where the person reaches into
# the arm the SSM shield has stopped (docs/research/safe-rl.md): the reward does not prefer the
# lifted hold, so the lift is asked of the actor directly. A quarter of each batch comes from
# the 5000 demonstration steps, and the actor loss adds the squared distance to their actions
# (alpha 2.5, Fujimoto & Gu's). Without the shields the same term did not stop a collapse into
# the table on grasp v1 (docs/research/grasp.md, round 5); behind the contact shield that
# collapse cannot happen.
base: tqc_shield_demo_lift
name: tqc_shield_demo_lift_bc
description: tqc_shield_demo_lift with a quarter of each batch from its demonstrations and TD3+BC's term on them.
demonstrations: {batch_share: 0.25, bc_alpha: 2.5}
