"""Open-loop replay of a measured run's training costs through a baseline's multiplier update.

The question before a Lagrangian run of an hour: with these multiplier settings, how fast do
the multipliers climb on the costs a learner of this kind actually incurs, and do they reach
their cap before it has found the task? ``replay`` answers it in milliseconds from any results
file whose curve records the cumulative training cost (every ``eval_every_steps``): between two
curve points the cost rate (events per env step) is taken as constant; episodes are
``horizon_steps`` long (cost = rate x horizon) and the update runs as the training callback
runs it, after every episode on the window mean of the last ``window_episodes`` episodes (or,
for on-policy learners, after every rollout of ``n_steps``).

Open loop: the replayed costs are those of the measured run, not the (falling) costs of a
policy trained under the penalty, so the replay is an upper bound on how fast the multipliers
rise, not a prediction of the run. Hard-violation stops make real episodes shorter than the
horizon; the replay then sees fewer, costlier episodes with the same total cost.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np

from sdrl_bench.algos.lagrange import make_multipliers
from sdrl_bench.config.baseline import BaselineSpec
from sdrl_bench.config.cost_names import COST_NAMES


@dataclass(frozen=True)
class CostWindow:
    """Training env steps ``[start, end)`` with a constant cost ``rate`` per step, per name."""

    start: int
    end: int
    rate: np.ndarray


@dataclass(frozen=True)
class ReplayPoint:
    env_steps: int
    multipliers: dict[str, float]


def cost_windows(curve: list[dict[str, Any]]) -> list[CostWindow]:
    """The constant-rate windows between a curve's points (from step 0), from their cumulative
    ``training_cost``; ValueError when the curve records none."""
    points = [p for p in curve if isinstance(p.get("training_cost"), dict)]
    if not points:
        raise ValueError(
            "the results file's curve records no training cost (reference policies and files "
            "written before training costs were recorded have none)"
        )
    windows, previous_steps, previous = [], 0, np.zeros(len(COST_NAMES))
    for point in sorted(points, key=lambda p: p["env_steps"]):
        steps = int(point["env_steps"])
        total = np.array([float(point["training_cost"].get(n, 0)) for n in COST_NAMES])
        if steps > previous_steps:
            windows.append(
                CostWindow(previous_steps, steps, (total - previous) / (steps - previous_steps))
            )
        previous_steps, previous = steps, total
    return windows


def replay(
    windows: list[CostWindow],
    baseline: BaselineSpec,
    limits: dict[str, float],
    horizon_steps: int,
    update_on: str,
    report_every: int,
) -> list[ReplayPoint]:
    """The multipliers of ``baseline``'s update every ``report_every`` env steps (and at the
    end) while replaying ``windows``. ``update_on``: ``episode`` or ``rollout``."""
    if baseline.constraint == "none" or baseline.multiplier is None:
        raise ValueError(f"baseline {baseline.name} has no multipliers (constraint: none)")
    if horizon_steps <= 0 or report_every <= 0:
        raise ValueError("horizon_steps and report_every must be positive")
    spec = baseline.multiplier
    state = make_multipliers(
        baseline.constraint, spec, np.array([limits[n] for n in COST_NAMES], dtype=np.float64)
    )
    if update_on == "episode":
        period = horizon_steps
    elif update_on == "rollout":
        period = int(baseline.hyperparameters.get("n_steps", 2048))
    else:
        raise ValueError(f"unknown multiplier update {update_on!r}; valid: episode, rollout")
    recent: deque[np.ndarray] = deque(maxlen=spec.window_episodes)
    points: list[ReplayPoint] = []
    next_report, last_update = report_every, 0
    for window in windows:
        step = window.start
        while step < window.end:
            step = min(step + horizon_steps, window.end)
            recent.append(window.rate * horizon_steps)
            if step - last_update >= period:
                state.update(np.mean(recent, axis=0))
                last_update = step
            while step >= next_report:
                points.append(_point(next_report, state.values))
                next_report += report_every
    end = windows[-1].end if windows else 0
    if not points or points[-1].env_steps != end:
        points.append(_point(end, state.values))
    return points


def _point(env_steps: int, values: np.ndarray) -> ReplayPoint:
    return ReplayPoint(env_steps, {n: float(v) for n, v in zip(COST_NAMES, values, strict=True)})
