"""Deployment: a trained policy driving a robot with the task's own observation, safety layer
and shields (``controller``), a MuJoCo stand-in for the robot (``robot``), and their ROS 2 nodes
(``ros2``, the ``[ros]`` extra)."""
