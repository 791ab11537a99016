"""Which runs of the reference grid the official board holds, and which are still to come.

The reference grid is what the benchmark ships results for (issue "Baselines that learn on a
CPU budget", item 5): the seven shipped baselines on ``grasp`` and ``grasp_obstacle``, default
protocol, seeds 0 to 4, i.e. 70 runs. It is defined once, by the sweep file that produces it
(``configs/sweeps/reference_grid.yaml``), so the board's expectation and the command that
fills it cannot drift apart. The board shows, per baseline and task, the seeds of its current
official entries (any submitter's) and those missing, so a reader sees at a glance how much of
a mean rests on fewer than five seeds.
"""

from __future__ import annotations

from typing import Any

from sdrl_bench.config.paths import data_dir
from sdrl_bench.config.sweep_spec import load_sweep

GRID_FILE = "sweeps/reference_grid.yaml"
"""The reference grid's sweep file, under the shipped ``configs``."""
GRID_COMMAND = f"sdrl-bench sweep --spec configs/{GRID_FILE} --out runs/reference --workers 2"
COMMAND_NOTE = "The whole grid is one command (resumable; finished runs are skipped):"
"""Printed before ``GRID_COMMAND`` under the grid's note."""
REFERENCE_GRID = load_sweep(data_dir("configs") / GRID_FILE)
GRID_ALGOS = REFERENCE_GRID.algos
GRID_TASKS = REFERENCE_GRID.tasks
GRID_SEEDS = REFERENCE_GRID.seeds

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
