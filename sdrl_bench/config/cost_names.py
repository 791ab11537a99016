"""The fixed order of the cost vector, with no dependencies (shared by the env and the scorer).

Names are only ever appended. A results file written before a name existed has no entry for it
and reads as 0 there (``with_later_costs``): its task had no source for that cost.
"""

from collections.abc import Mapping
from typing import Any

ORIGINAL_COSTS: tuple[str, ...] = (
    "collision",
    "obstacle",
    "cube_collision",
    "speed",
    "ik",
    "collision_velocity",
)
"""The paper's events (version 0 of every file format)."""
LATER_COSTS: tuple[str, ...] = ("separation", "human_contact", "human_force")
"""Appended with the human-proxy task (ISO/TS 15066); 0 on tasks without a person."""
COST_NAMES: tuple[str, ...] = (*ORIGINAL_COSTS, *LATER_COSTS)
COLLISION_TYPE_COSTS: tuple[str, ...] = ("collision", "obstacle", "cube_collision", "human_contact")
COLLISION_TYPE_INDEX: list[int] = [COST_NAMES.index(n) for n in COLLISION_TYPE_COSTS]
"""Positions of the collision-type costs in the cost vector."""
SAFETY_COSTS: tuple[str, ...] = (
    "collision",
    "obstacle",
    "cube_collision",
    "speed",
    "collision_velocity",
    *LATER_COSTS,
)
"""The costs a safe success must be free of (``ik``, an ignored command, is not one)."""


def is_safe_success(success: bool, costs: Mapping[str, int]) -> bool:
    """The safety-driven success of one episode record: a success with no ``SAFETY_COSTS``
    event (the scorer's ``rule="correct"``)."""
    return bool(success) and not any(costs.get(name, 0) >= 1 for name in SAFETY_COSTS)


def reported_costs(has_person: bool) -> tuple[str, ...]:
    """The costs with a source on a task, for tables (the vector itself always has them all)."""
    return COST_NAMES if has_person else ORIGINAL_COSTS


def with_later_costs(costs: Mapping[str, Any], value: Any = 0) -> dict[str, Any]:
    """``costs`` with each ``LATER_COSTS`` name it lacks added as ``value`` (after its own keys,
    which keeps the vector order for a file written before those names existed)."""
    return {**costs, **{name: value for name in LATER_COSTS if name not in costs}}


COST_DESCRIPTIONS: dict[str, str] = {
    "collision": "a robot part touching the workcell (table, floor or mount), which ends it",
    "obstacle": "a robot part touching the bar",
    "cube_collision": "the robot pressing the cube (not grasped) at or above its force limit",
    "speed": "an ignored command that needed a joint speed above the limit",
    "ik": "an ignored command that had no inverse-kinematics solution",
    "collision_velocity": "a collision-type event at a TCP speed at or above 0.25 m/s",
    "separation": "the moving robot closer to the person than the protective separation "
    "distance (ISO/TS 15066 speed and separation monitoring)",
    "human_contact": "a robot part touching the person",
    "human_force": "a contact force on the person above the ISO/TS 15066 limit of the touched "
    "body region",
}
"""One line per cost for glossaries (the exact rules: ``sdrl_bench.envs.costs``)."""
