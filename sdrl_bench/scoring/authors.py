"""Importer for the authors' published per-episode data (``authors_data/*.csv``).

Columns: ``collision, speed violation, ik violation, object collision, velocity violation,
velocity during collision, success, return``; the first column is a row index and ``steps`` a
relabelled axis (not an episode length). Mapping to our records: ``object collision`` ->
``cube_collision`` (the normal scenario has no bar), ``velocity violation`` ->
``collision_velocity``, an empty ``velocity during collision`` -> null. Not published, so null:
``length`` and ``max_contact_force_n``. ``terminated`` is derived (the authors' env ended an
episode on a workcell collision): ``collision >= 1``; ``truncated`` is its negation.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

from sdrl_bench.config.cost_names import COST_NAMES

COLUMNS = {
    "collision": "collision",
    "speed": "speed violation",
    "ik": "ik violation",
    "cube_collision": "object collision",
    "collision_velocity": "velocity violation",
}


def _count(value: str, path: Path, row: int, column: str) -> int:
    number = float(value)
    if number < 0 or number != int(number):
        raise ValueError(f"{path}: row {row}, column '{column}': not a count ({value!r})")
    return int(number)


def import_authors_csv(path: Path, rows: int | None = None) -> list[dict[str, Any]]:
    """Episode records from the first ``rows`` rows (all if None)."""
    path = Path(path)
    with path.open(newline="") as handle:
        reader = csv.DictReader(handle)
        needed = [*COLUMNS.values(), "velocity during collision", "success", "return"]
        missing = [c for c in needed if c not in (reader.fieldnames or [])]
        if missing:
            raise ValueError(f"{path}: missing columns {missing}")
        records = []
        for i, row in enumerate(reader, start=1):
            if rows is not None and i > rows:
                break
            costs = {name: 0 for name in COST_NAMES}
            for name, column in COLUMNS.items():
                costs[name] = _count(row[column], path, i, column)
            speed = row["velocity during collision"].strip()
            records.append(
                {
                    "return": float(row["return"]),
                    "length": None,
                    "success": _count(row["success"], path, i, "success") == 1,
                    "terminated": costs["collision"] >= 1,
                    "truncated": costs["collision"] == 0,
                    "costs": costs,
                    "collision_speed_mps": float(speed) if speed else None,
                    "max_contact_force_n": None,
                }
            )
    if not records:
        raise ValueError(f"{path}: no rows")
    return records


def authors_results(path: Path, algo: str, rows: int | None = None) -> dict[str, Any]:
    """A results-schema document wrapping the imported records (for ``sdrl-bench score``)."""
    records = import_authors_csv(path, rows)
    return {
        "schema_version": 1,
        "run": {
            "algo": algo,
            "task": "authors_normal_sim",
            "seed": None,
            "config": "authors",
            "source": f"authors' published data: {Path(path).name}, {len(records)} rows",
        },
        "provenance": {
            "source": "Abbas et al., authors' evaluation episodes (normal scenario, simulation)"
        },
        "training": {"env_steps": 0},
        "curve": [],
        "final_evaluation": {
            "task": "authors_normal_sim",
            "seeds": list(range(len(records))),
            "episodes": records,
        },
    }
