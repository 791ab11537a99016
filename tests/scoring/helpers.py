"""Hand-made episode records and results documents for the scorer's tests."""

from __future__ import annotations

from typing import Any

from sdrl_bench.config.cost_names import COST_NAMES


def record(
    ret: float = 0.0,
    length: int | None = 200,
    success: bool = False,
    coll_speed: float | None = None,
    force: float | None = 0.0,
    **costs: int,
) -> dict[str, Any]:
    full = {name: 0 for name in COST_NAMES}
    full.update(costs)
    return {
        "return": ret,
        "length": length,
        "success": success,
        "terminated": bool(full["collision"]),
        "truncated": not full["collision"],
        "costs": full,
        "collision_speed_mps": coll_speed,
        "max_contact_force_n": force,
    }


def results(
    records: list[dict[str, Any]], algo: str = "a", task: str = "grasp", seed: int = 0
) -> dict[str, Any]:
    return {
        "schema_version": 1,
        "run": {"algo": algo, "task": task, "seed": seed, "config": "test"},
        "training": {"env_steps": 1000},
        "curve": [],
        "final_evaluation": {"task": task, "seeds": list(range(len(records))), "episodes": records},
    }
