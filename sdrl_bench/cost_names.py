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
