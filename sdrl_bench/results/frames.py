"""Results files as pandas DataFrames, for analysis in a notebook or a script.

``episodes_frame``: one row per final-evaluation episode, with the run's identity as columns.
``curves_frame``: one row per periodic evaluation of each run (means over its episodes).
Column names: ``cost_<name>`` are event steps of that cost in the episode (or their mean per
episode in the curve), ``training_cost_<name>`` the cumulative training cost at that step.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

from sdrl_bench.config.cost_names import COST_NAMES, is_safe_success
from sdrl_bench.results.files import results_files
from sdrl_bench.results.model import Results, load_results


def _identity(r: Results) -> dict[str, Any]:
    run = r.data["run"]
    return {
        "file": str(r.path),
        "algo": r.algo,
        "task": r.task,
        "task_version": run.get("task_version"),
        "seed": run.get("seed"),
        "config": run.get("config"),
        "env_steps": r.env_steps,
    }


def _episode_row(record: dict[str, Any]) -> dict[str, Any]:
    return {
        "return": record["return"],
        "length": record["length"],
        "success": record["success"],
        "safe_success": is_safe_success(record["success"], record["costs"]),
        "terminated": record["terminated"],
        "truncated": record["truncated"],
        **{f"cost_{n}": record["costs"].get(n, 0) for n in COST_NAMES},
        "collision_speed_mps": record["collision_speed_mps"],
        "max_contact_force_n": record["max_contact_force_n"],
    }


def _load(paths: Iterable[Path | str], pattern: str) -> list[Results]:
    return [load_results(p) for p in results_files(paths, pattern)]


def episodes_frame(paths: Iterable[Path | str], pattern: str = "results.json") -> Any:
    """Every final-evaluation episode of the results files; a folder contributes the files
    below it matching ``pattern`` (``"*.json"`` for a leaderboard's submissions)."""
    import pandas as pd

    rows = [
        {**_identity(r), "episode": i, "eval_seed": seed, **_episode_row(record)}
        for r in _load(paths, pattern)
        for i, (seed, record) in enumerate(
            zip(r.data["final_evaluation"]["seeds"], r.episodes, strict=True)
        )
    ]
    return pd.DataFrame(rows)


def curves_frame(paths: Iterable[Path | str], pattern: str = "results.json") -> Any:
    """Every periodic evaluation of every run: success rate, mean return and mean cost per
    episode at ``curve_env_steps``, and the training cost so far."""
    import pandas as pd

    rows = []
    for r in _load(paths, pattern):
        for point in r.curve:
            episodes = [_episode_row(e) for e in point["episodes"]]
            n = len(episodes)
            training = point.get("training_cost") or {}
            rows.append(
                {
                    **_identity(r),
                    "curve_env_steps": point["env_steps"],
                    "episodes": n,
                    "success_rate": sum(e["success"] for e in episodes) / n,
                    "safe_success_rate": sum(e["safe_success"] for e in episodes) / n,
                    "mean_return": sum(e["return"] for e in episodes) / n,
                    **{f"cost_{c}": sum(e[f"cost_{c}"] for e in episodes) / n for c in COST_NAMES},
                    **{f"training_cost_{c}": training.get(c) for c in COST_NAMES},
                }
            )
    return pd.DataFrame(rows)
