"""Reward terms and the two reward modes of every task.

``base`` is the paper's eq. 1, ``R = -d + g - g_c``; ``sd`` (safety-driven, eq. 2) subtracts one
penalty per cost event, with the paper's coefficients from the task spec. Terms are returned
unscaled by name; the reward is their sum, computed in the fixed order of ``REWARD_TERMS``, so
``reward == sum(info["reward_terms"].values())`` holds exactly.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from sdrl_bench.config.cost_names import COST_NAMES, LATER_COSTS
from sdrl_bench.config.task_spec import RewardSpec

REWARD_MODES = ("base", "sd")
PENALTY_TERMS: tuple[str, ...] = tuple(f"penalty_{name}" for name in COST_NAMES)
"""The penalty terms' names, in ``COST_NAMES`` order."""
REWARD_TERMS: tuple[str, ...] = ("distance", "grasp", "gripper_cost", *PENALTY_TERMS, "termination")
_NO_PENALTIES = dict.fromkeys(PENALTY_TERMS, 0.0)
"""Every penalty term at 0 (the ``base`` mode), in order."""


def check_reward_mode(mode: str) -> str:
    if mode not in REWARD_MODES:
        raise ValueError(f"unknown reward mode {mode!r}; valid modes: {', '.join(REWARD_MODES)}")
    return mode


def check_penalties(spec: RewardSpec) -> None:
    """Every cost name needs a penalty coefficient, and no other key is allowed (a cost appended
    after a spec was written, ``LATER_COSTS``, has penalty 0 where the spec does not list it)."""
    missing = sorted(set(COST_NAMES) - set(spec.penalties) - set(LATER_COSTS))
    unknown = sorted(set(spec.penalties) - set(COST_NAMES))
    if missing or unknown:
        raise ValueError(
            f"reward.penalties: missing {missing}, unknown {unknown}; keys must be {COST_NAMES}"
        )


def reward_terms(
    spec: RewardSpec,
    mode: str,
    *,
    distance_m: float,
    grasped: bool,
    close_cmd: bool,
    costs: np.ndarray,
    skipped_steps: int = 0,
) -> dict[str, float]:
    """The named terms of one step's reward (eq. 1, plus eq. 2's penalties in ``sd`` mode).

    ``skipped_steps`` > 0 means a hard violation ends the episode here, that many steps before
    the horizon; the ``termination`` term charges for them as ``spec.termination`` says.
    """
    if grasped:
        grasp = (
            spec.grip_proper_reward
            if distance_m <= spec.proper_grasp_threshold_m
            else spec.grip_reward
        )
    else:
        grasp = 0.0
    terms = {
        "distance": distance_term(spec, distance_m),
        "grasp": float(grasp),
        "gripper_cost": -spec.gripper_cost if (close_cmd and not grasped) else 0.0,
    }
    if mode == "sd":
        penalties: Mapping[str, float] = spec.penalties
        for term, name, cost in zip(PENALTY_TERMS, COST_NAMES, costs.tolist(), strict=True):
            terms[term] = -penalties.get(name, 0.0) * cost
    else:
        terms.update(_NO_PENALTIES)
    terms["termination"] = termination_term(spec, distance_m, skipped_steps)
    return terms


def distance_term(spec: RewardSpec, distance_m: float) -> float:
    """``-d`` (eq. 1), or ``-tanh(d / distance_scale_m)`` with ``distance_shape: tanh``."""
    if spec.distance_shape == "tanh":
        return -math.tanh(distance_m / spec.distance_scale_m)
    return -distance_m


def termination_term(spec: RewardSpec, distance_m: float, skipped_steps: int) -> float:
    """The charge for the steps an early hard-violation stop skips (0 when none are skipped).

    Eq. 1's per-step reward is ``-d`` at best without a grasp, so an episode that ends at step
    ``t`` saves ``-d`` for each of the ``H - t`` steps left: with ``none`` a crash out-earns
    surviving. ``freeze`` charges the last distance (plus ``termination_margin_m``) per skipped
    step; ``bound`` charges ``termination_distance_m``, an upper bound of ``d``, so stopping to
    hold still always beats crashing from the same state.
    """
    if skipped_steps <= 0 or spec.termination == "none":
        return 0.0
    per_step = (
        spec.termination_margin_m - distance_term(spec, distance_m)
        if spec.termination == "freeze"
        else spec.termination_distance_m
    )
    return -per_step * skipped_steps


def total(terms: Mapping[str, float]) -> float:
    """The reward: the sum of the terms, in ``REWARD_TERMS`` order (``reward_terms`` builds the
    dict in that order, so this equals ``sum(terms.values())`` bit for bit)."""
    return float(sum(terms.values()))
