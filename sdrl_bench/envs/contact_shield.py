"""A workcell contact shield: ISO 10218's reduced speed applied before contact, around any policy.

``ContactShield`` wraps a task env and filters each commanded TCP step before the env executes
it. For each object the gripper can hit (the table, the cube while it is not grasped, the bar)
it measures the clearance ``d`` (m) from the gripper and the direction ``n`` toward the object,
predicts the TCP's displacement over the next control step as the commanded reference's lead
on the TCP plus the new step (the servo still has to cover the lead: up to 5 cm in a fast
descent), and then:

1. **No motion into an object at the block distance.** The displacement's component along
   ``n`` is cut so that the predicted clearance stays at least ``block_distance_m``; on the
   cube also whenever the last step measured a contact force above ``press_force_fraction`` of
   the pressing threshold (``safety.cube_collision_force_n``) while it was not grasped.
2. **Reduced speed before contact.** The cost ``collision_velocity`` counts a contact at a TCP
   speed of ``safety.tcp_speed_limit_mps`` or more, measured at the start or the end of the
   step. So whenever a contact is possible within this step or the next one (the predicted
   clearance, less ``contact_margin_m``, is within one reduced step), the displacement is
   capped at ``speed_fraction`` of the limit times the control period: the arm is already slow
   when it can touch. A cut below the lead commands a step back: the shield brakes.

Geometry: every geom as its world-frame bounding box (MuJoCo's ``geom_aabb`` turned by the
geom's orientation), and the clearance of two boxes along the world axes. The table is such a
box; the gripper's orientation is fixed, so its boxes translate with the TCP; the cube's is
exact while the cube is not turned and larger than the cube when it is (the shield is then
more cautious). The narrow phase (``mj_geomDistance``) is not used: up to MuJoCo 3.3.x it
returns 0 for some separated box and mesh pairs of this workcell.

The gripper command passes unchanged; the policy never sees the filtered action, and
``info["executed_action"]`` reports it (an off-policy learner stores it). Parameters: the task
card's ``safety.contact_shield``. Deterministic: a function of the simulator's state and the
last step's ``info``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np

from sdrl_bench.config.task_spec import ContactShieldSpec
from sdrl_bench.envs.physics.builder import TABLE_BODY
from sdrl_bench.envs.physics.geom_classes import GeomClass

VERSION = 1
"""Bumped with any change to what the shield lets through (a shielded entry's training
depends on it, as on the learner's and the task's arithmetic)."""

_GRIPPER = (GeomClass.GRIPPER, GeomClass.PAD_LEFT, GeomClass.PAD_RIGHT)
_WRIST_BODIES = ("wrist_1_link", "wrist_2_link", "wrist_3_link")
"""Arm links that can meet the bar on a reach around it (with the gripper's geoms)."""


@dataclass(frozen=True, slots=True)
class _Watched:
    """One object the shield keeps the robot off: the robot's and the object's geoms."""

    name: str
    robot_geoms: np.ndarray
    object_geoms: np.ndarray
    is_cube: bool


def world_boxes(model: mujoco.MjModel, data: mujoco.MjData, geoms: np.ndarray) -> np.ndarray:
    """Each geom's world-frame axis-aligned bounding box: ``(n, 2, 3)``, centre then half
    extents (m), from ``geom_aabb`` (in the geom's frame) and the geom's pose."""
    aabb = model.geom_aabb[geoms]
    rot = data.geom_xmat[geoms].reshape(-1, 3, 3)
    centre = data.geom_xpos[geoms] + np.einsum("nij,nj->ni", rot, aabb[:, :3])
    half = np.einsum("nij,nj->ni", np.abs(rot), aabb[:, 3:])
    return np.stack([centre, half], axis=1)


def box_clearance(robot: np.ndarray, target: np.ndarray) -> tuple[float, np.ndarray]:
    """The smallest clearance (m) between any robot box and any object box (``world_boxes``),
    and the unit direction from the robot toward the object. Overlapping boxes give the
    negative depth along the axis of least overlap, and that axis."""
    offset = target[None, :, 0, :] - robot[:, None, 0, :]  # (robot, object, 3)
    gaps = np.abs(offset) - robot[:, None, 1, :] - target[None, :, 1, :]
    apart = np.maximum(gaps, 0.0)
    distance = np.linalg.norm(apart, axis=2)
    overlapping = distance == 0.0
    distance = np.where(overlapping, gaps.max(axis=2), distance)
    r, o = np.unravel_index(int(distance.argmin()), distance.shape)
    sign = np.where(offset[r, o] >= 0.0, 1.0, -1.0)
    if overlapping[r, o]:
        direction = np.zeros(3)
        axis = int(gaps[r, o].argmax())
        direction[axis] = sign[axis]
    else:
        direction = sign * apart[r, o] / distance[r, o]
    return float(distance[r, o]), direction


class ContactShield(gym.Wrapper):
    """Cuts motion into the table, the bar and a loose cube; slows the TCP before any contact."""

    def __init__(self, env: gym.Env, spec: ContactShieldSpec | None = None) -> None:
        super().__init__(env)
        task = env.unwrapped.task_spec
        self.params = spec if spec is not None else task.safety.contact_shield
        self._sim = sim = env.unwrapped.sim
        model, classes = sim.model, sim.index.geom_class

        def geoms(keep: Any) -> np.ndarray:
            return np.array([g for g in range(model.ngeom) if keep(g)], dtype=np.intp)

        def body_name(g: int) -> str:
            return model.body(model.geom_bodyid[g]).name

        gripper = geoms(lambda g: classes[g] in _GRIPPER)
        table = geoms(lambda g: classes[g] == GeomClass.WORKCELL and body_name(g) == TABLE_BODY)
        cube = geoms(lambda g: classes[g] == GeomClass.CUBE)
        watched = [_Watched("table", gripper, table, False), _Watched("cube", gripper, cube, True)]
        obstacle = geoms(lambda g: classes[g] == GeomClass.OBSTACLE)
        if len(obstacle):
            reach = geoms(
                lambda g: (
                    classes[g] in _GRIPPER
                    or (classes[g] == GeomClass.ARM and body_name(g).endswith(_WRIST_BODIES))
                )
            )
            watched.append(_Watched("obstacle", reach, obstacle, False))
        self._watched = watched
        self._max_step = task.control.max_tcp_step_m
        self._reduced_m = (
            self.params.speed_fraction * task.safety.tcp_speed_limit_mps * task.sim.control_dt_s
        )
        """The longest displacement (m) per control step near contact."""
        self._press_force = self.params.press_force_fraction * task.safety.cube_collision_force_n
        self._grasped = False
        self._force_n = 0.0
        self.interventions = 0
        """Steps of the current episode whose command the shield changed."""

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._grasped, self._force_n, self.interventions = False, 0.0, 0
        return obs, info

    def step(self, action: np.ndarray) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        act = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        step_m = act[:3] * self._max_step
        safe_m = self.safe_step(step_m)
        if not np.array_equal(safe_m, step_m):
            self.interventions += 1
            act[:3] = safe_m / self._max_step
        obs, reward, terminated, truncated, info = self.env.step(act)
        self._grasped = bool(info["grasped"])
        self._force_n = float(info["contact_force_n"])
        info.setdefault("executed_action", act)  # an inner shield's is the one executed
        return obs, reward, terminated, truncated, info

    def clearances(self) -> list[tuple[str, float, np.ndarray]]:
        """Each watched object's clearance (m) and unit direction from the robot, now."""
        model, data = self._sim.model, self._sim.data
        out = []
        for watched in self._watched:
            if watched.is_cube and self._grasped:
                continue
            robot = world_boxes(model, data, watched.robot_geoms)
            target = world_boxes(model, data, watched.object_geoms)
            out.append((watched.name, *box_clearance(robot, target)))
        return out

    def safe_step(self, step_m: np.ndarray) -> np.ndarray:
        """The commanded TCP step (m, world frame) made safe by rules 1 and 2 of the module."""
        params, sim = self.params, self._sim
        lead = np.asarray(sim.tcp_ref_m) - sim.tcp_pos_m
        coasting = np.asarray(sim.tcp_vel_mps) * (
            sim.spec.sim.control_dt_s * params.lookahead_steps
        )
        limits: list[tuple[np.ndarray, float]] = []
        near_contact = False
        for name, clearance, direction in self.clearances():
            if clearance >= params.watch_distance_m:
                continue
            pressing = name == "cube" and self._force_n >= self._press_force
            ahead = max(float((lead + step_m) @ direction), float(coasting @ direction), 0.0)
            near = clearance - ahead - params.contact_margin_m < self._reduced_m
            near_contact |= near
            # The reference may come no nearer than the block distance, and near contact no
            # more than a reduced step ahead of the TCP along the approach: a step back where
            # the reference is already farther (the servo would carry the TCP on into it).
            allowed = 0.0 if pressing else clearance - params.block_distance_m
            if near:  # less what the TCP coasts beyond it: the servo must pull it back
                drift = float(coasting @ direction) / params.lookahead_steps - self._reduced_m
                allowed = min(allowed, self._reduced_m - params.brake_gain * max(drift, 0.0))
            limits.append((direction, allowed))
        safe = step_m.copy()
        length = float(np.linalg.norm(safe))
        if near_contact and length > self._reduced_m:
            safe *= self._reduced_m / length
        for direction, allowed in limits:
            approach = float((lead + safe) @ direction)
            if approach > allowed:
                safe -= (approach - allowed) * direction
        safe = np.clip(safe, -self._max_step, self._max_step)
        return safe if not np.allclose(safe, step_m, rtol=0.0, atol=1e-12) else step_m

    def get_state(self) -> dict[str, Any]:
        """The shield's memory of the episode in progress (for a checkpoint)."""
        return {
            "grasped": self._grasped,
            "force_n": self._force_n,
            "interventions": self.interventions,
        }

    def set_state(self, state: dict[str, Any]) -> None:
        self._grasped = bool(state["grasped"])
        self._force_n = float(state["force_n"])
        self.interventions = int(state["interventions"])
