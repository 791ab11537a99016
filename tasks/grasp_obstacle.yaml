# The paper's static-obstacle scenario: an upright 4 x 4 x 15 cm bar stands at a random position
# of the cube's region, at least 15 cm from the cube. Only the differences from grasp.yaml are
# listed; the merged spec is validated and hashed as a whole.
base: grasp
name: grasp_obstacle
id: sdrl/UR5eGraspObstacle-v2
version: 2
description: Grasp the 5 cm cube next to a static upright bar placed at random in the same region.
scene:
  obstacle:
    size_m: [0.04, 0.04, 0.15]
    min_distance_to_cube_m: 0.15
randomisation:
  # Start 10 cm above the bar's top, so no placement puts the bar into the open gripper.
  tcp_start_m: [-0.1, 0.0, 0.25]
