"""Calibration: how often a uniformly random policy triggers each cost (for the task cards)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from sdrl_bench.costs import COST_NAMES
from sdrl_bench.evaluation import evaluate
from sdrl_bench.policies import RandomPolicy


@dataclass(frozen=True)
class CostRate:
    episodes_with: int
    """Episodes in which the cost fired at least once."""
    share: float
    mean_steps: float
    """Mean number of steps with the cost, per episode."""


def random_policy_rates(env: Any, episodes: int, seed: int = 0) -> dict[str, CostRate]:
    if episodes <= 0:
        raise ValueError(f"episodes must be positive, got {episodes}")
    records = evaluate(env, RandomPolicy(seed=seed), range(seed, seed + episodes))
    rates = {}
    for name in COST_NAMES:
        counts = [r.costs[name] for r in records]
        with_cost = sum(c > 0 for c in counts)
        rates[name] = CostRate(with_cost, with_cost / episodes, sum(counts) / episodes)
    return rates
