"""Time to a policy: how soon each learner's official entries first do their task.

What a user waits for is a policy, not a gradient step. Per entry, from its periodic
evaluations (the learning curve): the env steps to the first evaluation with a success rate of
at least ``THRESHOLD``; the training wall time to it, from the run's mean training speed
(``training.timings_s.train_s`` over its env steps: evaluation and checkpoints left out, and
the speed taken as even over the run); and the area under the success curve, normalised to
[0, 1] (the mean success over the evaluation grid, which is evenly spaced). Per baseline the
medians over seeds, an entry that never reached the threshold counting as later than any
that did. A curve point of the paper's 3 episodes is noisier than one of the protocol's 10
today: the table says which its entries have.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from typing import Any

import numpy as np

THRESHOLD = 0.5

HEADER = [
    "baseline",
    "seeds",
    f"reached {THRESHOLD}",
    f"env steps to {THRESHOLD} (median; per seed)",
    f"training min to {THRESHOLD} (median)",
    "success AUC (mean)",
    "episodes per evaluation",
]
NOTE = (
    f"Time to a policy: per official entry, the env steps to its first periodic evaluation "
    f"with success ≥ {THRESHOLD}, the training time to it (from the run's mean training speed "
    "on its own machine; evaluation excluded), and the area under its success curve (0 to 1). "
    "Medians over seeds; '-' for a seed that never got there."
)


@dataclass(frozen=True)
class EntryTime:
    steps_to_threshold: int | None
    minutes_to_threshold: float | None
    auc: float
    episodes_per_evaluation: int


def entry_time(data: dict[str, Any]) -> EntryTime | None:
    """One entry's figures; None for an entry without periodic evaluations (references)."""
    curve = data.get("curve") or []
    if not curve:
        return None
    success = [float(np.mean([e["success"] for e in point["episodes"]])) for point in curve]
    steps = next(
        (int(p["env_steps"]) for p, s in zip(curve, success, strict=True) if s >= THRESHOLD),
        None,
    )
    training = data.get("training") or {}
    train_s = (training.get("timings_s") or {}).get("train_s")
    total = training.get("env_steps")
    minutes = None
    if steps is not None and train_s and total:
        minutes = float(train_s) * steps / float(total) / 60.0
    return EntryTime(steps, minutes, float(np.mean(success)), len(curve[0]["episodes"]))


def _median_with_never(values: list[float | None]) -> float | None:
    """The median, None (never) counting as later than every value; None if that is never."""
    ranked = sorted(values, key=lambda v: (v is None, v or 0.0))
    n = len(ranked)
    low, high = ranked[(n - 1) // 2], ranked[n // 2]
    if low is None or high is None:
        return None
    return (low + high) / 2.0


def rows(entries: list[tuple[str, str, dict[str, Any]]], task: str) -> list[list[str]]:
    """The table's rows for ``task`` from the board's ``(table, submitter, results)``
    entries: its current official learners, by algo."""
    by_algo: dict[str, list[EntryTime]] = defaultdict(list)
    for table, _, data in entries:
        if table != "official" or data["run"]["task"] != task:
            continue
        figures = entry_time(data)
        if figures is not None:
            by_algo[data["run"]["algo"]].append(figures)
    out = []
    for algo, times in sorted(by_algo.items()):
        steps = [t.steps_to_threshold for t in times]
        median_steps = _median_with_never([None if s is None else float(s) for s in steps])
        median_minutes = _median_with_never([t.minutes_to_threshold for t in times])
        per_seed = ", ".join("-" if s is None else f"{s // 1000}k" for s in steps)
        episodes = sorted({t.episodes_per_evaluation for t in times})
        out.append(
            [
                algo,
                str(len(times)),
                f"{sum(s is not None for s in steps)}/{len(times)}",
                ("not reached" if median_steps is None else f"{median_steps / 1000:.1f}k")
                + f" ({per_seed})",
                "-" if median_minutes is None else f"{median_minutes:.1f}",
                f"{np.mean([t.auc for t in times]):.3f}",
                ", ".join(str(e) for e in episodes),
            ]
        )
    return out
