"""The fixed order of the cost vector, with no dependencies (shared by the env and the scorer)."""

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
