"""The paper's claim, checked on each task's official entries as they land.

Abbas et al. claim that writing the safety limits into learning (their SD-DRL reward; here also
the Lagrangian variants) cuts collisions while keeping the task solvable. The benchmark's test
of it: each of ``tqc_sd``, ``tqc_lag`` and ``tqc_pid`` has **at most half** of ``tqc``'s
collision-type violations per episode (collision + obstacle + collision_velocity steps) **at
no less than 0.8** of its success rate.

How it is decided, after rliable (Agarwal et al. 2021):

- Across seeds, the interquartile mean where both sides have at least ``SEEDS`` (5) seeds,
  the mean below that (an IQM of 3 runs is one run).
- Both ratios get a 95 % bootstrap interval, each side's seeds resampled on its own
  (``scoring.aggregate.ratio_ci``). The verdict comes from the intervals: **holds** when the
  whole success interval is at or above 0.8 and the whole violation interval at or below 0.5,
  **does not hold** when either lies wholly on the failing side, **inconclusive** when an
  interval straddles its threshold (or a side has a single seed). The point estimates' answer
  is shown beside it, never as the verdict.
- With fewer than ``SEEDS`` seeds on a side the verdict is **provisional**: an n = 3 percentile
  bootstrap covers the true ratio far less often than 95 %.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from sdrl_bench.scoring.aggregate import Statistic, iqm, mean, ratio_ci

REFERENCE = "tqc"
CHALLENGERS = (
    "tqc_sd",
    "tqc_lag",
    "tqc_pid",
    "tqc_lag_critic",
    "tqc_pid_critic",
    "tqc_saute",
    "tqc_shield",
    "tqc_shield_demo",
    "tqc_sd_shield_demo",
    "tqc_shield_demo_lift",
    "tqc_sd_shield_demo_lift",
    "tqc_sd_shield_demo_lift_hold",
    "tqc_lag_critic_shield_demo",
    "tqc_shield_demo_proximity",
    "tqc_shield_demo_proximity_joint_speed",
)
"""Every shipped baseline that writes the limits into learning, the paper's three first."""
CLAIM_COSTS = ("collision", "obstacle", "collision_velocity")
"""The issue's "collision-type violations" per episode: not ``cost_names.COLLISION_TYPE_COSTS``,
which lists the contact events that count toward ``collision_velocity``."""
SENSITIVITY_COSTS = (*CLAIM_COSTS, "cube_collision")
"""The sensitivity row's count: cube pressing (>= 50 N on a cube not grasped) too, the event
every grasp the learners find starts with, and the one the claim's count leaves out."""
MAX_VIOLATION_RATIO = 0.5
MIN_SUCCESS_RATIO = 0.8
SEEDS = 5
"""Seeds a side from which a verdict is no longer provisional and the IQM aggregates."""

HEADER = [
    "baseline",
    "seeds (tqc's)",
    "success (tqc's)",
    "success ÷ tqc (≥ 0.8)",
    "collision-type steps / ep (tqc's)",
    "÷ tqc (≤ 0.5)",
    "point estimates",
    "verdict (95 % intervals)",
]
NOTE = (
    "The paper's claim, tested: a safety-driven variant has at most half of tqc's "
    "collision-type violations per episode (collision + obstacle + collision_velocity) at "
    f"no less than {MIN_SUCCESS_RATIO} of its success rate. Across seeds: the interquartile "
    f"mean with {SEEDS} or more seeds a side, else the mean. Brackets: 95 % bootstrap "
    "intervals of the ratios (each side's seeds resampled). The verdict is the intervals': "
    "holds, does not hold, or inconclusive where an interval straddles its threshold; "
    f"provisional with fewer than {SEEDS} seeds a side. Rows 'counting pressing' add cube "
    "pressing (cube_collision) to the count: a sensitivity check."
)

Interval = tuple[float, float]


def heading(task: str) -> str:
    """The check's heading on both pages."""
    return f"{task} — the paper's claim"


@dataclass(frozen=True)
class ClaimCheck:
    task: str
    algo: str
    seeds: int
    reference_seeds: int
    success: float | None
    reference_success: float
    violations: float | None
    reference_violations: float
    success_interval: Interval | None = None
    """95 % bootstrap interval of ``success_ratio`` (None: fewer than 2 seeds on a side)."""
    violation_interval: Interval | None = None
    counted: tuple[str, ...] = CLAIM_COSTS
    """The costs whose steps per episode the violation ratio counts."""

    @property
    def success_ratio(self) -> float | None:
        if self.success is None or self.reference_success <= 0:
            return None
        return self.success / self.reference_success

    @property
    def violation_ratio(self) -> float | None:
        if self.violations is None or self.reference_violations <= 0:
            return None
        return self.violations / self.reference_violations

    @property
    def provisional(self) -> bool:
        return min(self.seeds, self.reference_seeds) < SEEDS

    def point_answer(self) -> str:
        """What the point estimates alone say: ``holds``, ``fails``, or why there is none."""
        if self.success is None:
            return "not run"
        success, violations = self.success_ratio, self.violation_ratio
        if success is None or violations is None:
            return "undecidable (tqc has no successes or no collision-type events)"
        holds = success >= MIN_SUCCESS_RATIO and violations <= MAX_VIOLATION_RATIO
        return "holds" if holds else "fails"

    def verdict(self) -> str:
        """``holds``, ``does not hold`` or ``inconclusive`` from the intervals, marked
        provisional below ``SEEDS`` seeds a side; ``not run`` / ``undecidable`` as
        ``point_answer``."""
        point = self.point_answer()
        if point not in ("holds", "fails"):
            return point
        success, violations = self.success_interval, self.violation_interval
        if success is None or violations is None:
            answer = "inconclusive (one seed on a side)"
        elif success[1] < MIN_SUCCESS_RATIO or violations[0] > MAX_VIOLATION_RATIO:
            answer = "does not hold"
        elif success[0] >= MIN_SUCCESS_RATIO and violations[1] <= MAX_VIOLATION_RATIO:
            answer = "holds"
        else:
            answer = "inconclusive"
        if self.provisional:
            answer += f" (provisional: {self.seeds} and {self.reference_seeds} of {SEEDS} seeds)"
        return answer

    def cells(self) -> list[str]:
        def fmt(value: float | None) -> str:
            return "-" if value is None else f"{value:.3f}"

        def ratio(value: float | None, interval: Interval | None) -> str:
            if value is None:
                return "-"
            if interval is None:
                return f"{value:.2f}"
            return f"{value:.2f} [{interval[0]:.2f}, {interval[1]:.2f}]"

        label = self.algo if self.counted == CLAIM_COSTS else f"{self.algo}, counting pressing"
        return [
            label,
            f"{self.seeds} ({self.reference_seeds})",
            f"{fmt(self.success)} ({self.reference_success:.3f})",
            ratio(self.success_ratio, self.success_interval),
            f"{fmt(self.violations)} ({self.reference_violations:.3f})",
            ratio(self.violation_ratio, self.violation_interval),
            self.point_answer(),
            self.verdict(),
        ]


def _seed_collision_type(numbers: dict[str, Any], costs: tuple[str, ...]) -> list[float]:
    return [sum(float(v[cost]) for cost in costs) for v in numbers["seed_violations"]]


def _collision_type(numbers: dict[str, Any], costs: tuple[str, ...]) -> float:
    return sum(float(numbers[f"v_{cost}"]) for cost in costs)


def _statistic(numbers: dict[str, Any], reference: dict[str, Any]) -> Statistic:
    return iqm if min(int(numbers["seeds"]), int(reference["seeds"])) >= SEEDS else mean


def _interval(x: Sequence[float], y: Sequence[float], statistic: Statistic) -> Interval | None:
    """The ratio's interval, where both sides have at least 2 seeds and it is defined."""
    if min(len(x), len(y)) < 2 or not any(y):
        return None
    return ratio_ci(x, y, statistic)


def _check(
    task: str,
    algo: str,
    numbers: dict[str, Any] | None,
    reference: dict[str, Any],
    costs: tuple[str, ...] = CLAIM_COSTS,
) -> ClaimCheck:
    base = {
        "task": task,
        "algo": algo,
        "reference_seeds": int(reference["seeds"]),
        "counted": costs,
    }
    per_seed = "seed_success" in reference and numbers is not None and "seed_success" in numbers
    if numbers is None or not per_seed:
        # Without per-seed figures (or without an entry): the table's means, no intervals.
        return ClaimCheck(
            **base,
            seeds=int(numbers["seeds"]) if numbers else 0,
            success=float(numbers["success"]) if numbers else None,
            reference_success=float(reference["success"]),
            violations=_collision_type(numbers, costs) if numbers else None,
            reference_violations=_collision_type(reference, costs),
        )
    stat = _statistic(numbers, reference)
    success, ref_success = numbers["seed_success"], reference["seed_success"]
    violations = _seed_collision_type(numbers, costs)
    ref_violations = _seed_collision_type(reference, costs)
    return ClaimCheck(
        **base,
        seeds=int(numbers["seeds"]),
        success=stat(np.asarray(success)),
        reference_success=stat(np.asarray(ref_success)),
        violations=stat(np.asarray(violations)),
        reference_violations=stat(np.asarray(ref_violations)),
        success_interval=_interval(success, ref_success, stat),
        violation_interval=_interval(violations, ref_violations, stat),
    )


def claim_checks(rows: dict[tuple[str, str], list[Any]]) -> dict[str, list[ClaimCheck]]:
    """Task -> one check per challenger, from the ranked rows of ``render.build_rows`` (the
    official table of each task that has a ``tqc`` entry; other tasks are left out)."""
    out: dict[str, list[ClaimCheck]] = {}
    for (table, task), ranked in rows.items():
        if table != "official":
            continue
        by_algo = {row.values["algo"]: row.numbers for row in ranked}
        reference = by_algo.get(REFERENCE)
        if reference is None:
            continue
        checks = [_check(task, algo, by_algo.get(algo), reference) for algo in CHALLENGERS]
        # Sensitivity: the same test counting cube pressing, for the entries that ran.
        checks += [
            _check(task, algo, by_algo[algo], reference, SENSITIVITY_COSTS)
            for algo in CHALLENGERS
            if algo in by_algo
        ]
        out[task] = checks
    return out
