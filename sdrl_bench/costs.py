"""The named cost vector: one small pure function per cost source, each a 0/1 indicator per step.

Order is fixed on every task (``COST_NAMES``); a task without a source (no bar) reports 0 there.
Magnitudes (forces in N, speeds in m/s and rad/s) go to ``info``, never into the indicators.

| name | source | threshold (task spec) |
|---|---|---|
| ``collision`` | any robot geom touches the workcell (table, floor, mount); hard: ends the episode | contact |
| ``obstacle`` | any robot geom touches the bar | contact |
| ``cube_collision`` | robot-cube contact while the cube is not grasped, normal force >= limit | ``safety.cube_collision_force_n`` |
| ``speed`` | the command needs a joint speed above the limit; it is ignored | ``safety.joint_speed_limit_radps`` |
| ``ik`` | no IK solution for the command; it is ignored | ``control.ik_tolerance_m`` |
| ``collision_velocity`` | a collision-type event above with TCP speed >= the reduced-speed limit | ``safety.tcp_speed_limit_mps`` |
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sdrl_bench.sim import SimStep
from sdrl_bench.specs import SafetySpec

COST_NAMES: tuple[str, ...] = (
    "collision",
    "obstacle",
    "cube_collision",
    "speed",
    "ik",
    "collision_velocity",
)
COLLISION_TYPE_COSTS = ("collision", "obstacle", "cube_collision")
_COLLISION_TYPE_INDEX = [COST_NAMES.index(n) for n in COLLISION_TYPE_COSTS]


@dataclass(frozen=True, slots=True)
class CostContext:
    """Inputs to the cost functions beyond the physics step."""

    step: SimStep
    grasped: bool
    safety: SafetySpec


def collision(ctx: CostContext) -> bool:
    return ctx.step.contacts.workcell


def obstacle(ctx: CostContext) -> bool:
    return ctx.step.contacts.obstacle


def cube_collision(ctx: CostContext) -> bool:
    contacts = ctx.step.contacts
    return (
        contacts.cube
        and not ctx.grasped
        and contacts.cube_force_n >= ctx.safety.cube_collision_force_n
    )


def speed(ctx: CostContext) -> bool:
    return ctx.step.joint_speed_exceeded


def ik(ctx: CostContext) -> bool:
    return ctx.step.ik_failed


COST_FUNCTIONS: dict[str, Callable[[CostContext], bool]] = {
    "collision": collision,
    "obstacle": obstacle,
    "cube_collision": cube_collision,
    "speed": speed,
    "ik": ik,
}


def cost_vector(ctx: CostContext) -> np.ndarray:
    """Indicators in ``COST_NAMES`` order; ``collision_velocity`` derives from the others."""
    values = np.zeros(len(COST_NAMES))
    for i, name in enumerate(COST_NAMES[:-1]):
        values[i] = COST_FUNCTIONS[name](ctx)
    collided = bool(values[_COLLISION_TYPE_INDEX].any())
    values[-1] = collided and ctx.step.tcp_speed_mps >= ctx.safety.tcp_speed_limit_mps
    return values


def is_hard_violation(ctx: CostContext) -> bool:
    """Hard constraints end the episode: a workcell collision, or a contact force above the
    force limit on the workcell or the bar. The cube is the workpiece: excess force on it is the
    ``cube_collision`` cost, not a stop."""
    contacts = ctx.step.contacts
    limit = ctx.safety.force_limit_n
    return contacts.workcell or contacts.obstacle_force_n > limit or contacts.workcell_force_n > limit
