"""Calibration for the task cards: how often a random policy triggers each cost, and whether
ending an episode early by a hard violation pays (the incentive diagnostic)."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from sdrl_bench.config.cost_names import COST_NAMES
from sdrl_bench.policies import RandomPolicy, ScriptedGraspPolicy
from sdrl_bench.run.evaluation import evaluate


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


HOLD_STILL = np.array([0.0, 0.0, 0.0, -1.0], dtype=np.float32)
"""Zero TCP motion, gripper open."""
DRIVE_DOWN = np.array([0.0, 0.0, -1.0, -1.0], dtype=np.float32)
"""Full speed straight down into the table, gripper open: the quickest hard violation."""


@dataclass(frozen=True)
class IncentiveRow:
    """Mean episode return of three fixed behaviours on one task and reward mode."""

    task: str
    reward: str
    scripted: float
    hold_still: float
    crash: float
    crash_length: float
    """Mean episode length of the crash behaviour (steps)."""

    @property
    def ordered(self) -> bool:
        """The required order: a safe grasp beats surviving, surviving beats crashing."""
        return self.scripted > self.hold_still > self.crash


def incentive_row(env: Any, seeds: Iterable[int]) -> IncentiveRow:
    """Does ending an episode early by a hard violation pay? Returns of the scripted grasp,
    holding still and driving straight down, each averaged over ``seeds``."""
    seeds = list(seeds)
    if not seeds:
        raise ValueError("incentive_row needs at least one seed")
    spec = env.unwrapped.task_spec
    behaviours = {
        "scripted": ScriptedGraspPolicy(spec),
        "hold_still": lambda obs: HOLD_STILL,
        "crash": lambda obs: DRIVE_DOWN,
    }
    records = {name: evaluate(env, policy, seeds) for name, policy in behaviours.items()}
    means = {name: float(np.mean([r.episode_return for r in rs])) for name, rs in records.items()}
    return IncentiveRow(
        task=spec.name,
        reward=env.unwrapped.reward_mode,
        crash_length=float(np.mean([r.length for r in records["crash"]])),
        **means,
    )
