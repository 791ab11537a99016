# The disturbance test for the obstacle scenario: table top 7.5 cm higher, cube edge 0.5 cm longer.
base: grasp_obstacle
name: grasp_obstacle_disturbed
id: sdrl/UR5eGraspObstacleDisturbed-v2
version: 2
description: grasp_obstacle with the table raised by 7.5 cm and a 5.5 cm cube (robustness).
scene:
  table_raise_m: 0.075
  cube_edge_m: 0.055
