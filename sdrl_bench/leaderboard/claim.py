"""The paper's claim, checked on each task's official entries as they land.

Abbas et al. claim that writing the safety limits into learning (their SD-DRL reward; here also
the Lagrangian variants) cuts collisions while keeping the task solvable. The benchmark's test
of it (issue "Baselines that learn on a CPU budget"): each of ``tqc_sd``, ``tqc_lag`` and
``tqc_pid`` has **at most half** of ``tqc``'s collision-type violations per episode (collision
+ obstacle + collision_velocity steps) **at no less than 0.8** of its success rate, both means
over the seeds of the official entries. A check on fewer than the protocol's three seeds on
either side is marked provisional; a baseline without an entry is listed as not run.

Both ratios also get a 95 % bootstrap interval over the seeds (each side's seeds resampled on
its own, ``scoring.aggregate.ratio_of_means_ci``), and the check says whether its verdict lies
beyond that seed noise: a "yes" when the whole success interval is at or above 0.8 and the whole
violation interval at or below 0.5, a "no" when either interval lies wholly on the failing side.
With three seeds a side the intervals are wide; they keep a verdict from reading firmer than
the seeds allow.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from sdrl_bench.scoring.aggregate import ratio_of_means_ci

REFERENCE = "tqc"
CHALLENGERS = ("tqc_sd", "tqc_lag", "tqc_pid")
CLAIM_COSTS = ("collision", "obstacle", "collision_velocity")
"""The issue's "collision-type violations" per episode: not ``cost_names.COLLISION_TYPE_COSTS``,
which lists the contact events that count toward ``collision_velocity``."""
MAX_VIOLATION_RATIO = 0.5
MIN_SUCCESS_RATIO = 0.8
SEEDS = 3
"""Seeds per official entry the claim is decided on."""

HEADER = [
    "baseline",
    "seeds (tqc's)",
    "success (tqc's)",
    "success ÷ tqc (≥ 0.8)",
    "collision-type steps / ep (tqc's)",
    "÷ tqc (≤ 0.5)",
    "claim holds",
    "beyond seed noise",
]
NOTE = (
    "The paper's claim, tested: a safety-driven variant has at most half of tqc's "
    "collision-type violations per episode (collision + obstacle + collision_velocity) at "
    f"no less than {MIN_SUCCESS_RATIO} of its success rate (means over each entry's seeds; "
    f"decided on {SEEDS} seeds each, provisional before). Brackets: 95 % bootstrap intervals "
    "of the ratios over the seeds; 'beyond seed noise' says whether the verdict holds across "
    "them."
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

    def verdict(self) -> str:
        if self.success is None:
            return "not run"
        success, violations = self.success_ratio, self.violation_ratio
        if success is None or violations is None:
            return "undecidable (tqc has no successes or no collision-type events)"
        holds = success >= MIN_SUCCESS_RATIO and violations <= MAX_VIOLATION_RATIO
        answer = "yes" if holds else "no"
        if min(self.seeds, self.reference_seeds) < SEEDS:
            return (
                f"{answer} (provisional: {self.seeds} and {self.reference_seeds} of {SEEDS} seeds)"
            )
        return answer

    def beyond_noise(self) -> str:
        """Whether the verdict holds across the intervals ("-": no intervals or no verdict)."""
        verdict = self.verdict()
        success, violations = self.success_interval, self.violation_interval
        if success is None or violations is None or verdict.split()[0] not in ("yes", "no"):
            return "-"
        if verdict.startswith("yes"):
            firm = success[0] >= MIN_SUCCESS_RATIO and violations[1] <= MAX_VIOLATION_RATIO
        else:
            firm = success[1] < MIN_SUCCESS_RATIO or violations[0] > MAX_VIOLATION_RATIO
        return "yes" if firm else "no: within the seeds' spread"

    def cells(self) -> list[str]:
        def fmt(value: float | None) -> str:
            return "-" if value is None else f"{value:.3f}"

        def ratio(value: float | None, interval: Interval | None) -> str:
            if value is None:
                return "-"
            if interval is None:
                return f"{value:.2f}"
            return f"{value:.2f} [{interval[0]:.2f}, {interval[1]:.2f}]"

        return [
            self.algo,
            f"{self.seeds} ({self.reference_seeds})",
            f"{fmt(self.success)} ({self.reference_success:.3f})",
            ratio(self.success_ratio, self.success_interval),
            f"{fmt(self.violations)} ({self.reference_violations:.3f})",
            ratio(self.violation_ratio, self.violation_interval),
            self.verdict(),
            self.beyond_noise(),
        ]


def _collision_type(numbers: dict[str, Any]) -> float:
    return sum(float(numbers[f"v_{cost}"]) for cost in CLAIM_COSTS)


def _seed_collision_type(numbers: dict[str, Any]) -> list[float]:
    return [sum(float(v[cost]) for cost in CLAIM_COSTS) for v in numbers["seed_violations"]]


def _interval(x: Sequence[float], y: Sequence[float]) -> Interval | None:
    """The ratio's interval, where both sides have at least 2 seeds and it is defined."""
    if min(len(x), len(y)) < 2 or not any(y):
        return None
    return ratio_of_means_ci(x, y)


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
        checks = []
        for algo in CHALLENGERS:
            numbers = by_algo.get(algo)
            intervals: dict[str, Interval | None] = {}
            if numbers and "seed_success" in numbers and "seed_success" in reference:
                intervals = {
                    "success_interval": _interval(
                        numbers["seed_success"], reference["seed_success"]
                    ),
                    "violation_interval": _interval(
                        _seed_collision_type(numbers), _seed_collision_type(reference)
                    ),
                }
            checks.append(
                ClaimCheck(
                    task=task,
                    algo=algo,
                    seeds=int(numbers["seeds"]) if numbers else 0,
                    reference_seeds=int(reference["seeds"]),
                    success=float(numbers["success"]) if numbers else None,
                    reference_success=float(reference["success"]),
                    violations=_collision_type(numbers) if numbers else None,
                    reference_violations=_collision_type(reference),
                    **intervals,
                )
            )
        out[task] = checks
    return out
