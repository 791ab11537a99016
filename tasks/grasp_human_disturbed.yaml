# The paper's disturbance test applied to the shared-workspace task: table top 7.5 cm higher,
# cube edge 0.5 cm longer (the person's reach heights follow the raised table). For
# evaluating policies trained on `grasp_human` (robustness), not training.
base: grasp_human
name: grasp_human_disturbed
id: sdrl/UR5eGraspHumanDisturbed-v3
version: 3
description: grasp_human with the table raised by 7.5 cm and a 5.5 cm cube (evaluation of robustness).
scene:
  table_raise_m: 0.075
  cube_edge_m: 0.055
