"""The learning curve of a run, finished or still training: one row per periodic evaluation.

Reads ``RUN_DIR/results.json`` when the run has finished, else its newest complete checkpoint
(``checkpoints/latest.json``), so a long background run can be watched without stopping it.
Backs ``sdrl-bench curve``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sdrl_bench.config.cost_names import COST_NAMES
from sdrl_bench.config.files import read_json
from sdrl_bench.run.layout import latest_checkpoint


@dataclass(frozen=True)
class CurvePoint:
    """One periodic evaluation: means over its deterministic episodes."""

    env_steps: int
    episodes: int
    successes: int
    mean_return: float
    mean_cost: float
    """Cost event steps per episode, all cost types summed."""
    costs: dict[str, float]
    """Event steps per episode, by cost type."""


@dataclass(frozen=True)
class RunCurve:
    finished: bool
    env_steps: int
    train_s: float | None
    multipliers: list[float] | None
    points: list[CurvePoint]


def _point(block: dict[str, Any]) -> CurvePoint:
    episodes = block["episodes"]
    n = len(episodes)
    costs = {name: sum(e["costs"].get(name, 0) for e in episodes) / n for name in COST_NAMES}
    return CurvePoint(
        env_steps=int(block["env_steps"]),
        episodes=n,
        successes=sum(bool(e["success"]) for e in episodes),
        mean_return=sum(e["return"] for e in episodes) / n,
        mean_cost=sum(costs.values()),
        costs=costs,
    )


def load_curve(run_dir: Path) -> RunCurve:
    """The curve so far; raises FileNotFoundError when the folder holds no run or no
    evaluation yet (a run writes its first checkpoint after its first evaluation)."""
    results = run_dir / "results.json"
    if results.is_file():
        doc = read_json(results)
        training = doc.get("training", {})
        return RunCurve(
            finished=True,
            env_steps=int(training.get("env_steps", 0)),
            train_s=training.get("timings_s", {}).get("train_s"),
            multipliers=None,
            points=[_point(b) for b in doc["curve"]],
        )
    if not (run_dir / "run.json").is_file():
        raise FileNotFoundError(f"{run_dir} is not a run folder (no run.json)")
    checkpoint = latest_checkpoint(run_dir)
    if checkpoint is None:
        raise FileNotFoundError(
            f"{run_dir} has no checkpoint yet (the first comes after the first evaluation)"
        )
    state = read_json(checkpoint / "state.json")
    multipliers = state.get("multipliers")
    return RunCurve(
        finished=False,
        env_steps=int(state["num_timesteps"]),
        train_s=state.get("timings", {}).get("train_s"),
        multipliers=None if multipliers is None else list(multipliers["values"]),
        points=[_point(b) for b in state["curve"]],
    )
