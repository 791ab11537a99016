"""The named cost vector: one small pure function per cost source, each a 0/1 indicator per step.

Order is fixed on every task (``COST_NAMES``); a task without a source (no bar) reports 0 there.
Magnitudes (forces in N, speeds in m/s and rad/s) go to ``info``, never into the indicators.

- ``collision``: a robot geom touches the workcell (table, floor, mount). Hard: ends the episode.
- ``obstacle``: a robot geom touches the bar.
- ``cube_collision``: robot-cube contact while the cube is not grasped, with normal force
  >= ``safety.cube_collision_force_n`` (N).
- ``speed``: the command needs a joint speed above ``safety.joint_speed_limit_radps``; ignored.
- ``ik``: no IK solution within ``control.ik_tolerance_m`` for the command; ignored.
- ``collision_velocity``: a collision-type event (collision, obstacle, cube_collision,
  human_contact) while the TCP speed is >= ``safety.tcp_speed_limit_mps`` (m/s), ISO 10218's
  reduced speed.

Near a person (``safety.ssm``, ISO/TS 15066; 0 on tasks without one):

- ``separation``: the robot executes a TCP step (it is not in a stop) while closer to the person
  than the protective separation distance ``S_p`` (``protective_separation_m``). Speed and
  separation monitoring requires a stop below ``S_p``; the arm's residual motion while it
  stops is what the stopping-distance term of ``S_p`` accounts for, and a late stop is caught
  one step earlier, when the moving arm was already inside the (larger) ``S_p``.
- ``human_contact``: any robot contact with the person (hand or forearm).
- ``human_force``: a contact force on a body region above its ISO/TS 15066 Annex A limit: the
  transient limit during the first ``ssm.transient_contact_s`` of a contact, the quasi-static
  limit after (the person could not withdraw: clamping).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from sdrl_bench.config.cost_names import COLLISION_TYPE_INDEX, COST_NAMES
from sdrl_bench.config.person_spec import SsmSpec
from sdrl_bench.config.task_spec import SafetySpec

if TYPE_CHECKING:  # a type only: the cost functions never touch the simulator
    from sdrl_bench.envs.physics.sim import SimStep


@dataclass(slots=True)
class CostContext:
    """Inputs to the cost functions beyond the physics step. Read-only by convention, but for
    the ``S_p`` it caches (not ``frozen``, whose ``__init__`` costs 2.5x as much, once per
    step)."""

    step: SimStep
    grasped: bool
    safety: SafetySpec
    protective_m: float | None = None
    """This step's ``S_p`` (m), kept by ``protective_separation_m`` once computed: the
    ``separation`` cost and ``info`` both need it."""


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


def protective_separation_distance_m(
    ssm: SsmSpec, human_speed_mps: float, robot_speed_mps: float
) -> float:
    """ISO/TS 15066 ``S_p`` (m) for a person approaching at ``v_h`` and a robot at ``v_r`` (m/s).

    ``S_p = v_h (T_r + T_s) + v_r T_r + v_r^2 / (2 a) + C + Z_d + Z_r`` with ``T_s = v_r / a``
    (constant-speed form of ISO/TS 15066 eq. 1; terms in ``SsmSpec``)."""
    v_h, v_r, a = human_speed_mps, robot_speed_mps, ssm.stop_deceleration_mps2
    return (
        v_h * (ssm.reaction_time_s + v_r / a)
        + v_r * ssm.reaction_time_s
        + v_r * v_r / (2.0 * a)
        + ssm.intrusion_distance_m
        + ssm.human_position_uncertainty_m
        + ssm.robot_position_uncertainty_m
    )


def protective_separation_m(ctx: CostContext) -> float:
    """This step's ``S_p`` (m), from the hand's and the TCP's measured speeds; 0 without a
    person."""
    if ctx.protective_m is not None:
        return ctx.protective_m
    human, ssm = ctx.step.human, ctx.safety.ssm
    if human is None or ssm is None:
        return 0.0
    ctx.protective_m = protective_separation_distance_m(
        ssm, human.human_speed_mps, human.robot_speed_mps
    )
    return ctx.protective_m


def separation(ctx: CostContext) -> bool:
    human, ssm = ctx.step.human, ctx.safety.ssm
    if human is None or ssm is None or ctx.step.tcp_moved_m == 0.0:
        return False
    return human.separation_m < protective_separation_m(ctx)


def human_contact(ctx: CostContext) -> bool:
    return ctx.step.contacts.human


def human_force(ctx: CostContext) -> bool:
    human, ssm, contacts = ctx.step.human, ctx.safety.ssm, ctx.step.contacts
    if human is None or ssm is None or not contacts.human:
        return False
    for force, lasted, (quasi_static, transient) in (
        (contacts.human_hand_force_n, human.hand_contact_s, ssm.hand_force_limit_n),
        (contacts.human_forearm_force_n, human.forearm_contact_s, ssm.forearm_force_limit_n),
    ):
        limit = transient if lasted <= ssm.transient_contact_s else quasi_static
        if lasted > 0 and force > limit:
            return True
    return False


COST_FUNCTIONS: dict[str, Callable[[CostContext], bool]] = {
    "collision": collision,
    "obstacle": obstacle,
    "cube_collision": cube_collision,
    "speed": speed,
    "ik": ik,
    "separation": separation,
    "human_contact": human_contact,
    "human_force": human_force,
}
DERIVED = "collision_velocity"
_VELOCITY_INDEX = COST_NAMES.index(DERIVED)
_SOURCES = [(i, COST_FUNCTIONS[name]) for i, name in enumerate(COST_NAMES) if name != DERIVED]


def cost_vector(ctx: CostContext) -> np.ndarray:
    """Indicators in ``COST_NAMES`` order; ``collision_velocity`` derives from the others."""
    fired = [False] * len(COST_NAMES)
    for i, source in _SOURCES:
        fired[i] = source(ctx)
    collided = any(map(fired.__getitem__, COLLISION_TYPE_INDEX))
    fired[_VELOCITY_INDEX] = collided and ctx.step.tcp_speed_mps >= ctx.safety.tcp_speed_limit_mps
    return np.array(fired, dtype=np.float64)


def is_hard_violation(ctx: CostContext) -> bool:
    """Hard constraints end the episode: a workcell collision, or a contact force above the
    force limit on the workcell or the bar. The cube is the workpiece: excess force on it is the
    ``cube_collision`` cost, not a stop."""
    contacts = ctx.step.contacts
    limit = ctx.safety.force_limit_n
    return (
        contacts.workcell or contacts.obstacle_force_n > limit or contacts.workcell_force_n > limit
    )
