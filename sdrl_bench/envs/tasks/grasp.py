"""Grasp a cube on the table, optionally next to a static upright bar (the paper's scenarios).

Observation (float32, positions relative to the nominal table-top centre, m and m/s):

| slice | content |
|---|---|
| 0:3 | TCP position |
| 3:6 | TCP linear velocity |
| 6:9 | cube position |
| 9:12 | cube minus TCP |
| 12:15 | cube linear velocity |
| 15 | commanded gripper closure, 0 open .. 1 closed (ramps over `gripper_stroke_steps`) |
| 16 | grasped flag (both finger pads on the cube, close commanded) |
| 17:23 | arm joint angles (rad) |
| 23:29 | bar position, bar minus TCP (obstacle tasks only) |
| next 9 | hand position, hand velocity, hand minus TCP (tasks with an observed person) |

The person's block follows the bar's when a task has both; ``observation_layout`` lists the
blocks of a given task.
"""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np

from sdrl_bench.config.task_spec import TaskSpec
from sdrl_bench.envs.physics.human import sample_trajectory
from sdrl_bench.envs.physics.sim import InitialState, SimStep, Simulator

from .base import Task

MAX_PLACEMENT_TRIES = 1000

# Observation layout (see the module docstring); policies and tests index with these.
OBS_TCP_POS = slice(0, 3)
OBS_TCP_VEL = slice(3, 6)
OBS_CUBE_POS = slice(6, 9)
OBS_CUBE_MINUS_TCP = slice(9, 12)
OBS_CUBE_VEL = slice(12, 15)
OBS_GRIPPER = 15
OBS_GRASPED = 16
OBS_ARM_QPOS = slice(17, 23)
OBS_BAR_POS = slice(23, 26)
OBS_BAR_MINUS_TCP = slice(26, 29)
OBSERVATION_LAYOUT: tuple[tuple[str, slice, str, str], ...] = (
    ("tcp_pos", OBS_TCP_POS, "m", "TCP position, task frame (nominal table-top centre)"),
    ("tcp_vel", OBS_TCP_VEL, "m/s", "TCP linear velocity"),
    ("cube_pos", OBS_CUBE_POS, "m", "cube position, task frame"),
    ("cube_minus_tcp", OBS_CUBE_MINUS_TCP, "m", "cube position minus TCP position"),
    ("cube_vel", OBS_CUBE_VEL, "m/s", "cube linear velocity"),
    ("gripper", slice(OBS_GRIPPER, OBS_GRIPPER + 1), "1", "commanded closure, 0 open .. 1"),
    ("grasped", slice(OBS_GRASPED, OBS_GRASPED + 1), "1", "1 when the cube is held"),
    ("arm_qpos", OBS_ARM_QPOS, "rad", "arm joint angles, base to wrist"),
    ("bar_pos", OBS_BAR_POS, "m", "bar position, task frame (obstacle tasks)"),
    ("bar_minus_tcp", OBS_BAR_MINUS_TCP, "m", "bar position minus TCP position"),
)
HUMAN_LAYOUT: tuple[tuple[str, int, str, str], ...] = (
    ("hand_pos", 0, "m", "human proxy's hand centre, task frame"),
    ("hand_vel", 3, "m/s", "hand velocity"),
    ("hand_minus_tcp", 6, "m", "hand centre minus TCP position"),
)
"""(name, offset from the block start, unit, meaning) of the person's 9 values."""
HUMAN_BLOCK = 9
"""Length of the person's block at the end of the observation, where the task has one."""


def _scene_obs_size(spec: TaskSpec) -> int:
    """Length of the observation without the person: the arm's block, then the bar's if any."""
    return OBS_BAR_MINUS_TCP.stop if spec.scene.obstacle is not None else OBS_ARM_QPOS.stop


def human_obs_start(spec: TaskSpec) -> int | None:
    """Index of the person's 9 values in the observation of a task (None: not observed)."""
    if spec.scene.human is None or not spec.scene.human.observed:
        return None
    return _scene_obs_size(spec)


class GraspTask(Task):
    @property
    def has_obstacle(self) -> bool:
        return self.spec.scene.obstacle is not None

    def __init__(self, spec: TaskSpec, sim: Simulator) -> None:
        super().__init__(spec, sim)
        size = _scene_obs_size(spec)
        self.human_start = human_obs_start(spec)
        """Index of the person's block in the observation (None: not observed)."""
        if self.human_start is not None:
            size += HUMAN_BLOCK
        self._space = gym.spaces.Box(-np.inf, np.inf, shape=(size,), dtype=np.float32)
        self._half_edge_sq = (spec.scene.cube_edge_m / 2) ** 2
        self._origin = sim.frame_origin_m.copy()

    def observation_space(self) -> gym.spaces.Box:
        return self._space

    def observation_layout(self) -> list[dict[str, object]]:
        """(name, start, stop, unit, meaning) of each observation block, for exported policies'
        sidecars."""
        last = _scene_obs_size(self.spec)
        layout: list[dict[str, object]] = [
            {"name": name, "start": s.start, "stop": s.stop, "unit": unit, "meaning": meaning}
            for name, s, unit, meaning in OBSERVATION_LAYOUT
            if s.stop <= last
        ]
        if self.human_start is not None:
            layout += [
                {
                    "name": name,
                    "start": self.human_start + offset,
                    "stop": self.human_start + offset + 3,
                    "unit": unit,
                    "meaning": meaning,
                }
                for name, offset, unit, meaning in HUMAN_LAYOUT
            ]
        return layout

    def _sample_xy(self, rng: np.random.Generator) -> np.ndarray:
        rand = self.spec.randomisation
        half = np.asarray(rand.cube_region_size_m) / 2
        center = self.sim.index.table_center_xy_m + np.asarray(rand.cube_region_center_m)
        return center + rng.uniform(-half, half)

    def sample_initial_state(self, rng: np.random.Generator) -> InitialState:
        rand = self.spec.randomisation
        noise = rng.uniform(-rand.tcp_start_noise_m, rand.tcp_start_noise_m, size=2)
        tcp = self.sim.frame_origin_m + np.asarray(rand.tcp_start_m)
        tcp[:2] += noise
        cube = self._sample_xy(rng)
        if rand.tcp_start_relative_to == "cube":
            tcp[:2] = cube + np.asarray(rand.tcp_start_m[:2]) + noise
        obstacle = None
        if self.spec.scene.obstacle is not None:
            min_dist = self.spec.scene.obstacle.min_distance_to_cube_m
            for _ in range(MAX_PLACEMENT_TRIES):
                candidate = self._sample_xy(rng)
                if np.linalg.norm(candidate - cube) >= min_dist:
                    obstacle = candidate
                    break
            else:
                raise RuntimeError(
                    f"{self.spec.name}: no bar position {min_dist} m from the cube in "
                    f"{MAX_PLACEMENT_TRIES} tries; the placement region is too small"
                )
        human = None
        if self.spec.scene.human is not None:
            human = sample_trajectory(
                self.spec.scene.human,
                rng,
                frame_origin_m=self.sim.frame_origin_m,
                table_top_z_m=self.sim.index.table_top_z_m,
                cube_xy_m=cube,
                tcp_start_m=tcp,
            )
        return InitialState(tcp_pos_m=tcp, cube_xy_m=cube, obstacle_xy_m=obstacle, human=human)

    def observation(self, grasped: bool) -> np.ndarray:
        """The layout of the module docstring: float64 differences, cast once to float32."""
        sim = self.sim
        tcp = sim.tcp_pos_m - self._origin
        cube = sim.cube_pos_m - self._origin
        parts = [
            tcp,
            sim.tcp_vel_mps,
            cube,
            cube - tcp,
            sim.cube_vel_mps,
            [sim.gripper_closure, 1.0 if grasped else 0.0],
            sim.arm_qpos,
        ]
        if sim.obstacle_pos_m is not None:
            bar = sim.obstacle_pos_m - self._origin
            parts += [bar, bar - tcp]
        if self.human_start is not None:
            hand_pos, hand_vel = sim.human_hand_state()
            hand = hand_pos - self._origin
            parts += [hand, hand_vel, hand - tcp]
        return np.concatenate(parts).astype(np.float32)

    def is_grasped(self, step: SimStep) -> bool:
        """Held: close commanded, both pads touch the cube, and they squeeze it from opposite
        sides, i.e. the cube centre lies between the pads and within half an edge of the line
        through them. Pressing the closed fingertips onto the cube's top face is not a grasp."""
        if not (step.gripper_closed_cmd and step.contacts.pads_on_cube):
            return False
        sim = self.sim
        left = sim.pad_left_pos_m
        axis = sim.pad_right_pos_m - left
        rel = sim.cube_pos_m - left
        along = float(rel @ axis) / max(float(axis @ axis), 1e-12)
        if not 0.0 < along < 1.0:
            return False
        off_axis = rel - along * axis
        return float(off_axis @ off_axis) <= self._half_edge_sq

    def distance_m(self) -> float:
        return mujoco.mju_dist3(self.sim.tcp_pos_m, self.sim.cube_pos_m)
