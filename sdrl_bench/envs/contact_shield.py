"""A workcell contact shield: ISO 10218's reduced speed applied before contact, around any policy.

``ContactShield`` wraps a task env and filters each commanded TCP step before the env executes
it. For each object the gripper can hit (the table, the cube while it is not grasped, the bar)
it measures the clearance ``d`` (m) from the gripper and the direction ``n`` toward the object,
predicts the TCP's displacement over the next control step as the commanded reference's lead
on the TCP plus the new step (the servo still has to cover the lead: up to 5 cm in a fast
descent), and then:

1. **No motion into an object at the block distance** (``block_distance_m``; for a loose
   cube ``cube_block_distance_m``). The displacement's component along
   ``n`` is cut so that the predicted clearance stays at least ``block_distance_m``; on the
   cube also whenever the last step measured a contact force above ``press_force_fraction`` of
   the pressing threshold (``safety.cube_collision_force_n``) while it was not grasped.
2. **Reduced speed before contact.** The cost ``collision_velocity`` counts a contact at a TCP
   speed of ``safety.tcp_speed_limit_mps`` or more, measured at the start or the end of the
   step. So whenever a contact is possible within this step or the next one (the predicted
   clearance, less ``contact_margin_m``, is within one reduced step), the displacement is
   capped at ``speed_fraction`` of the limit times the control period: the arm is already slow
   when it can touch. A cut below the lead commands a step back: the shield brakes.

Geometry: points on the robot geoms' collision surfaces (``surface_points``: a mesh's
vertices, face centres and edge midpoints; a box's corners, edge and face midpoints), moved
with the geoms, against the table, cube and bar boxes (``box_clearance``). The gripper's
orientation is fixed, so its points translate with the TCP. The narrow phase
(``mj_geomDistance``) is not used: up to MuJoCo 3.3.x it returns 0 for some separated box and
mesh pairs of this workcell. Bounding boxes are not enough either: a Panda finger's reaches
7 mm inside its pad, and a shield on them left a learner no way down around the cube.

Two more rules come from the arm's dynamics: a descent coasts (the shoulder's drive at its
limit carries the TCP on at 0.2-0.3 m/s whatever the reference), so where the measured velocity
alone would bring the robot within the block distance of the table or the bar in one step, the
reference is sent a full step back; and ``brake_gain`` brakes in proportion to any approach
speed above the reduced one.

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

from sdrl_bench.config.baseline import SHIELD_VERSIONS
from sdrl_bench.config.task_spec import ContactShieldSpec
from sdrl_bench.envs.physics.builder import TABLE_BODY
from sdrl_bench.envs.physics.geom_classes import GeomClass
from sdrl_bench.envs.shield_base import Shield

VERSION = SHIELD_VERSIONS["contact"]
"""Bumped (in ``config.baseline.SHIELD_VERSIONS``) with any change to what the shield lets
through. 2: clearances from points on the collision surfaces, not bounding boxes."""

_GRIPPER = (GeomClass.GRIPPER, GeomClass.PAD_LEFT, GeomClass.PAD_RIGHT)
_WRIST_BODIES = ("wrist_1_link", "wrist_2_link", "wrist_3_link")
"""Arm links that can meet the bar on a reach around it (with the gripper's geoms)."""


@dataclass(frozen=True, slots=True)
class _Watched:
    """One object the shield keeps the robot off: the robot's and the object's geoms."""

    name: str
    robot_geoms: list[tuple[int, np.ndarray]]
    """Each robot geom and its ``surface_points``."""
    object_geoms: np.ndarray
    """Box geoms."""
    is_cube: bool


def surface_points(model: mujoco.MjModel, geom: int) -> np.ndarray:
    """Points on a robot geom's collision surface, in the geom's frame (m): a mesh's vertices,
    face centres and edge midpoints; a box's corners, edge midpoints and face centres. Spaced
    a few mm apart on the gripper, so the nearest of them is within the block distance of the
    surface's true nearest point."""
    if model.geom_type[geom] == mujoco.mjtGeom.mjGEOM_BOX:
        half = model.geom_size[geom]
        grid = np.array(np.meshgrid(*[(-1.0, 0.0, 1.0)] * 3, indexing="ij")).reshape(3, -1).T
        return grid[np.abs(grid).sum(axis=1) > 0] * half  # all but the centre
    if model.geom_type[geom] != mujoco.mjtGeom.mjGEOM_MESH:
        raise ValueError(f"geom {model.geom(geom).name}: the shield handles boxes and meshes")
    mesh = int(model.geom_dataid[geom])
    start, count = int(model.mesh_vertadr[mesh]), int(model.mesh_vertnum[mesh])
    vertices = np.asarray(model.mesh_vert[start : start + count], dtype=np.float64)
    first, faces = int(model.mesh_faceadr[mesh]), int(model.mesh_facenum[mesh])
    triangles = vertices[np.asarray(model.mesh_face[first : first + faces])]
    midpoints = 0.5 * (triangles + np.roll(triangles, 1, axis=1))
    return np.concatenate([vertices, triangles.mean(axis=1), midpoints.reshape(-1, 3)])


def box_clearance(
    points: np.ndarray, centre: np.ndarray, rotation: np.ndarray, half: np.ndarray
) -> tuple[float, np.ndarray]:
    """The smallest clearance (m) from ``points`` (world frame) to a box (its centre, 3x3
    rotation and half sizes), and the unit direction from that point toward the box. A point
    inside gives minus its depth below the nearest face, and the direction into that face."""
    local = (points - centre) @ rotation
    excess = np.abs(local) - half
    outside = np.linalg.norm(np.maximum(excess, 0.0), axis=1)
    inside = excess.max(axis=1)
    distance = np.where(inside > 0.0, outside, inside)
    i = int(distance.argmin())
    if distance[i] > 0.0:
        nearest = centre + rotation @ np.clip(local[i], -half, half)
        return float(distance[i]), (nearest - points[i]) / distance[i]
    axis = int(excess[i].argmax())
    return float(distance[i]), -np.sign(local[i, axis]) * rotation[:, axis]


class ContactShield(Shield):
    """Cuts motion into the table, the bar and a loose cube; slows the TCP before any contact."""

    NAME = "contact"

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

        def with_points(ids: np.ndarray) -> list[tuple[int, np.ndarray]]:
            return [(int(g), surface_points(model, int(g))) for g in ids]

        gripper = with_points(geoms(lambda g: classes[g] in _GRIPPER))
        table = geoms(lambda g: classes[g] == GeomClass.WORKCELL and body_name(g) == TABLE_BODY)
        cube = geoms(lambda g: classes[g] == GeomClass.CUBE)
        watched = [_Watched("table", gripper, table, False), _Watched("cube", gripper, cube, True)]
        obstacle = geoms(lambda g: classes[g] == GeomClass.OBSTACLE)
        if len(obstacle):
            reach = with_points(
                geoms(
                    lambda g: (
                        classes[g] in _GRIPPER
                        or (classes[g] == GeomClass.ARM and body_name(g).endswith(_WRIST_BODIES))
                    )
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

    def clear(self) -> None:
        """Forget the episode: nothing held, no force, no intervention."""
        super().clear()
        self._grasped, self._force_n = False, 0.0

    def parameters(self) -> dict[str, Any]:
        return self.params.model_dump()

    def step(self, action: np.ndarray) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        act = self.filter(action)
        obs, reward, terminated, truncated, info = self.env.step(act)
        self.observe(grasped=bool(info["grasped"]), contact_force_n=float(info["contact_force_n"]))
        info.setdefault("executed_action", act)  # an inner shield's is the one executed
        return obs, reward, terminated, truncated, info

    def filter(self, action: np.ndarray) -> np.ndarray:
        """The action clipped to [-1, 1] with its TCP step made safe (counts interventions)."""
        act = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        step_m = act[:3] * self._max_step
        safe_m = self.safe_step(step_m)
        if not np.array_equal(safe_m, step_m):
            self.interventions += 1
            act[:3] = safe_m / self._max_step
        return act

    def observe(self, *, grasped: bool, contact_force_n: float) -> None:
        """What the last step measured that the next filter needs: whether the cube is held
        (a held cube is no obstacle) and the largest contact force (N, the pressing rule)."""
        self._grasped = grasped
        self._force_n = contact_force_n

    def clearances(self) -> list[tuple[str, float, np.ndarray]]:
        """Each watched object's clearance (m) and unit direction from the robot, now."""
        data = self._sim.data
        out = []
        for watched in self._watched:
            if watched.is_cube and self._grasped:
                continue
            points = np.concatenate(
                [
                    data.geom_xpos[g] + local @ data.geom_xmat[g].reshape(3, 3).T
                    for g, local in watched.robot_geoms
                ]
            )
            best = (np.inf, np.zeros(3))
            for g in watched.object_geoms:
                rotation = data.geom_xmat[g].reshape(3, 3)
                size = self._sim.model.geom_size[g]
                found = box_clearance(points, data.geom_xpos[g], rotation, size)
                best = found if found[0] < best[0] else best
            out.append((watched.name, *best))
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
            coasting_in = float(coasting @ direction)  # over the lookahead
            ahead = max(float((lead + step_m) @ direction), coasting_in, 0.0)
            near = clearance - ahead - params.contact_margin_m < self._reduced_m
            near_contact |= near
            # The reference may come no nearer than the block distance, and near contact no
            # more than a reduced step ahead of the TCP along the approach: a step back where
            # the reference is already farther (the servo would carry the TCP on into it).
            block = params.cube_block_distance_m if name == "cube" else params.block_distance_m
            allowed = 0.0 if pressing else clearance - block
            coast = coasting_in / params.lookahead_steps  # in one step
            if name != "cube" and coast > clearance - block:
                # The TCP coasts past the block distance within a step whatever the reference
                # (a drive at its limit in a descent): the reference goes back a full step.
                allowed = -self._max_step
            if near:  # less what the TCP coasts beyond it: the servo must pull it back
                drift = coast - self._reduced_m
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
        return {"grasped": self._grasped, "force_n": self._force_n, **super().get_state()}

    def set_state(self, state: dict[str, Any]) -> None:
        super().set_state(state)
        self._grasped = bool(state["grasped"])
        self._force_n = float(state["force_n"])
