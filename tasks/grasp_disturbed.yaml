# The paper's disturbance test for the normal scenario: table top 7.5 cm higher, cube edge
# 0.5 cm longer. Meant for evaluating policies trained on `grasp` (robustness), not training.
base: grasp
name: grasp_disturbed
id: sdrl/UR5eGraspDisturbed-v2
version: 2
description: grasp with the table raised by 7.5 cm and a 5.5 cm cube (evaluation of robustness).
scene:
  table_raise_m: 0.075
  cube_edge_m: 0.055
