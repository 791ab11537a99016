"""The grid of a sweep, validated whole before anything starts, and each cell's state on disk.

A cell is one normal run folder, ``OUT/<task>/<algo>/seed<S>``: *done* when it holds a valid
``results.json``, *interrupted* when it holds ``run.json`` but no results (it is resumed), *new*
otherwise. Re-running a sweep therefore skips finished work and resumes the rest.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from sdrl_bench.algos import registry
from sdrl_bench.config.sweep_spec import SweepSpec, load_sweep, parse_seeds
from sdrl_bench.results.model import ResultsError, load_results
from sdrl_bench.run.layout import default_run_dir, run_key
from sdrl_bench.run.runner import RunRequest, resolve_request

__all__ = ["GridRun", "State", "SweepSpec", "expand_grid", "load_sweep", "parse_seeds"]

State = Literal["new", "interrupted", "done"]


@dataclass
class GridRun:
    algo: str
    task: str
    seed: int
    out: Path
    request: RunRequest
    status: str = "queued"
    attempts: int = 0
    steps_done: int = 0
    total_steps: int = 0
    error: str | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def name(self) -> str:
        return run_key(self.task, self.algo, self.seed)

    def state(self) -> State:
        results = self.out / "results.json"
        if results.is_file():
            try:
                load_results(results)
                return "done"
            except ResultsError:
                pass  # a damaged results file: run again from the checkpoints
        return "interrupted" if (self.out / "run.json").is_file() else "new"


def expand_grid(spec: SweepSpec, out: Path) -> list[GridRun]:
    """Every cell of the grid; any unknown name anywhere is an error before anything starts."""
    runs = []
    for task in spec.tasks:
        for algo in spec.algos:
            for seed in spec.seeds:
                req = RunRequest(
                    algo=algo,
                    task=task,
                    seed=seed,
                    config=spec.config,
                    steps=spec.steps,
                    overrides=dict(spec.overrides),
                )
                resolved = resolve_request(req)  # raises on unknown algo/task/config/override
                run = GridRun(
                    algo,
                    task,
                    seed,
                    default_run_dir(Path(out), task, algo, seed),
                    req,
                    total_steps=resolved["protocol"].total_env_steps
                    if registry.family_of(resolved["baseline"]).learns
                    else 0,
                )
                runs.append(run)
    return runs
