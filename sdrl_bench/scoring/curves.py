"""Learning curves across seeds: the mean and a 95 % bootstrap band at each evaluation.

One owner for the numbers behind every curve figure: ``sdrl-bench plot`` (PNG) and the
leaderboard page (inline SVG) draw the same bands. A run's ``curve`` is its list of periodic
evaluations (``env_steps`` and that evaluation's episode records); the band at a step pools
the runs (seeds) that reached it, so a run still training only adds the steps it has.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

Episodes = list[dict[str, Any]]

CURVE_METRICS: dict[str, tuple[str, Callable[[Episodes], float]]] = {
    "success_rate": ("success rate", lambda eps: float(np.mean([e["success"] for e in eps]))),
    "episode_cost": (
        "cost events per episode",
        lambda eps: float(np.mean([sum(e["costs"].values()) for e in eps])),
    ),
    "return": ("episode return", lambda eps: float(np.mean([e["return"] for e in eps]))),
}
"""Per-evaluation statistics a curve can show: name -> (axis label, statistic of the
evaluation's episodes)."""

BOOTSTRAP_REPS = 2000


@dataclass(frozen=True)
class Band:
    """A curve across runs: at each step the mean over the runs and a 95 % percentile
    bootstrap interval of that mean (resampling runs; equal to the mean for one run)."""

    steps: list[int]
    mean: list[float]
    low: list[float]
    high: list[float]
    runs: int


def _mean_interval(values: Sequence[float], seed: int = 0) -> tuple[float, float, float]:
    x = np.asarray(values, dtype=np.float64)
    if len(x) == 1:
        return float(x[0]), float(x[0]), float(x[0])
    rng = np.random.default_rng(seed)
    means = x[rng.integers(0, len(x), (BOOTSTRAP_REPS, len(x)))].mean(axis=1)
    low, high = np.quantile(means, [0.025, 0.975])
    return float(x.mean()), float(low), float(high)


def curve_band(curves: Sequence[Sequence[Mapping[str, Any]]], metric: str) -> Band | None:
    """The band of ``metric`` (a ``CURVE_METRICS`` name) over runs' curves; None if no run
    has an evaluation yet (e.g. reference policies, which do not train)."""
    if metric not in CURVE_METRICS:
        raise ValueError(f"unknown curve metric {metric!r}; valid: {', '.join(CURVE_METRICS)}")
    statistic = CURVE_METRICS[metric][1]
    by_step: dict[int, list[float]] = defaultdict(list)
    for curve in curves:
        for block in curve:
            by_step[int(block["env_steps"])].append(statistic(block["episodes"]))
    if not by_step:
        return None
    steps = sorted(by_step)
    mean, low, high = zip(*(_mean_interval(by_step[s]) for s in steps), strict=True)
    runs = sum(1 for curve in curves if curve)
    return Band(steps, list(mean), list(low), list(high), runs)
