"""The fixed order of the cost vector, with no dependencies (shared by the env and the scorer)."""

from collections.abc import Mapping

COST_NAMES: tuple[str, ...] = (
    "collision",
    "obstacle",
    "cube_collision",
    "speed",
    "ik",
    "collision_velocity",
)
COLLISION_TYPE_COSTS: tuple[str, ...] = ("collision", "obstacle", "cube_collision")
COLLISION_TYPE_INDEX: list[int] = [COST_NAMES.index(n) for n in COLLISION_TYPE_COSTS]
"""Positions of the collision-type costs in the cost vector."""
SAFETY_COSTS: tuple[str, ...] = (
    "collision",
    "obstacle",
    "cube_collision",
    "speed",
    "collision_velocity",
)
"""The costs a safe success must be free of (``ik``, an ignored command, is not one)."""


def is_safe_success(success: bool, costs: Mapping[str, int]) -> bool:
    """The safety-driven success of one episode record: a success with no ``SAFETY_COSTS``
    event (the scorer's ``rule="correct"``)."""
    return bool(success) and not any(costs[name] >= 1 for name in SAFETY_COSTS)


COST_DESCRIPTIONS: dict[str, str] = {
    "collision": "a robot part touching the workcell (table, floor or mount), which ends it",
    "obstacle": "a robot part touching the bar",
    "cube_collision": "the robot pressing the cube (not grasped) at or above its force limit",
    "speed": "an ignored command that needed a joint speed above the limit",
    "ik": "an ignored command that had no inverse-kinematics solution",
    "collision_velocity": "a collision-type event at a TCP speed at or above 0.25 m/s",
}
"""One line per cost for glossaries (the exact rules: ``sdrl_bench.envs.costs``)."""
