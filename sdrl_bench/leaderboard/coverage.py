"""Which runs of the reference grid the official board holds, and which are still to come.

The reference grid is what the benchmark ships results for (issue "Baselines that learn on a
CPU budget", item 5): the seven shipped baselines on ``grasp`` and ``grasp_obstacle``, default
protocol, seeds 0, 1 and 2, i.e. 42 runs. The board shows, per baseline and task, the seeds of
its current official entries (any submitter's) and those missing, so a reader sees at a glance
how much of a mean rests on fewer than three seeds.
"""

from __future__ import annotations

from typing import Any

GRID_ALGOS = ("tqc", "tqc_sd", "tqc_lag", "tqc_pid", "ppo_lag", "scripted", "random")
GRID_TASKS = ("grasp", "grasp_obstacle")
GRID_SEEDS = (0, 1, 2)

HEADER = ["baseline", *GRID_TASKS]


def held_seeds(entries: list[tuple[str, str, dict[str, Any]]]) -> dict[tuple[str, str], set[int]]:
    """(algo, task) -> seeds of its current official entries, over the grid's cells."""
    held: dict[tuple[str, str], set[int]] = {(a, t): set() for a in GRID_ALGOS for t in GRID_TASKS}
    for table, _, data in entries:
        run = data["run"]
        cell = (run["algo"], run["task"])
        if table == "official" and cell in held and run.get("seed") in GRID_SEEDS:
            held[cell].add(int(run["seed"]))
    return held


def note(held: dict[tuple[str, str], set[int]]) -> str:
    total = len(GRID_ALGOS) * len(GRID_TASKS) * len(GRID_SEEDS)
    done = sum(len(seeds) for seeds in held.values())
    return (
        f"The reference grid: {len(GRID_ALGOS)} baselines on {len(GRID_TASKS)} tasks, seeds "
        f"{', '.join(map(str, GRID_SEEDS))}, default protocol. The board holds {done} of "
        f"its {total} runs as current official entries."
    )


def rows(held: dict[tuple[str, str], set[int]]) -> list[list[str]]:
    """One row per baseline: per task the seeds held, and the missing ones."""

    def cell(seeds: set[int]) -> str:
        missing = [s for s in GRID_SEEDS if s not in seeds]
        have = ", ".join(str(s) for s in sorted(seeds)) or "none"
        return have if not missing else f"{have} (to come: {', '.join(map(str, missing))})"

    return [[algo, *(cell(held[(algo, task)]) for task in GRID_TASKS)] for algo in GRID_ALGOS]
