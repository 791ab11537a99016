"""The one evaluation loop: run a policy for given seeds and return per-episode records.

Records carry exactly the fields of the results model (``sdrl_bench.results.model``); the scorer
recomputes every summary from them.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass
from typing import Any, Protocol

import numpy as np

from sdrl_bench.config.cost_names import COLLISION_TYPE_INDEX, COST_NAMES
from sdrl_bench.results.model import RECORD_FIELDS

_OPTIONAL = ("min_separation_margin_m", "shield_interventions", "shield_change")
"""Record fields left out where they do not apply (no person, no shield)."""

PROFILE_BEFORE = 10
PROFILE_AFTER = 5


class Predictor(Protocol):
    def predict(self, obs: np.ndarray, deterministic: bool = True) -> tuple[np.ndarray, Any]: ...


PolicyLike = Callable[[np.ndarray], np.ndarray] | Predictor


@dataclass(frozen=True)
class EpisodeRecord:
    """One evaluation episode. ``costs`` counts the steps with each event."""

    seed: int
    episode_return: float
    length: int
    success: bool
    terminated: bool
    truncated: bool
    costs: dict[str, int]
    collision_speed_mps: float | None
    """Mean TCP speed over the steps with a collision-type event (m/s); None if none."""
    max_contact_force_n: float
    min_separation_margin_m: float | None = None
    """Tasks with a person: min over steps of separation - S_p (m); None elsewhere."""
    shield_interventions: int | None = None
    """Behind a shield: steps whose executed action differed from the policy's; None else."""
    shield_change: float | None = None
    """Behind a shield: mean ``|a_policy - a_executed|`` over those steps; None if none."""
    collision_profile: list[float] | None = None
    """TCP speed (m/s) over the ``PROFILE_BEFORE`` steps before the episode's first
    collision-type event, at it, and ``PROFILE_AFTER`` steps after (fewer if it ended): the
    paper's Fig. 3. Stored beside the records, not in them."""

    def to_json(self) -> dict[str, Any]:
        """The results-schema record (the seed is listed once per evaluation, not here)."""
        data = asdict(self)
        data.pop("seed")
        data.pop("collision_profile")
        data["return"] = data.pop("episode_return")
        return {
            key: data[key] for key in RECORD_FIELDS if key not in _OPTIONAL or data[key] is not None
        }


def _act(policy: PolicyLike, obs: np.ndarray) -> np.ndarray:
    if hasattr(policy, "predict"):
        action, _ = policy.predict(obs, deterministic=True)  # type: ignore[union-attr]
        return np.asarray(action)
    return np.asarray(policy(obs))  # type: ignore[operator]


def run_episode(
    env: Any, policy: PolicyLike, seed: int, on_step: Callable[[], None] | None = None
) -> EpisodeRecord:
    """One episode from ``reset(seed=seed)``; a policy with ``reseed`` (random) is reseeded
    with the episode's seed, so every record is reproducible on its own. ``on_step`` is called
    after the reset and after every step (``eval --video`` grabs a frame there)."""
    if hasattr(policy, "reseed"):
        policy.reseed(seed)
    obs, _ = env.reset(seed=seed)
    if on_step is not None:
        on_step()
    total = 0.0
    counts = np.zeros(len(COST_NAMES), dtype=np.int64)
    collision_speeds: list[float] = []
    max_force = 0.0
    recent_speeds: deque[float] = deque(maxlen=PROFILE_BEFORE + 1)
    profile: list[float] | None = None
    after = 0
    length = 0
    terminated = truncated = False
    info: dict[str, Any] = {"is_success": False}
    margin: float | None = None
    interventions: int | None = None
    changes: list[float] = []
    while not (terminated or truncated):
        action = _act(policy, obs)
        obs, reward, terminated, truncated, info = env.step(action)
        executed = info.get("executed_action")
        if executed is not None:
            change = float(np.linalg.norm(np.clip(action, -1.0, 1.0) - executed))
            interventions = (interventions or 0) + (change > 0.0)
            if change > 0.0:
                changes.append(change)
        if on_step is not None:
            on_step()
        total += float(info.get("task_reward", reward))  # the task's, under Sauté too
        length += 1
        cost = info["cost"]
        counts += cost.astype(np.int64)
        speed = float(info["tcp_speed_mps"])
        recent_speeds.append(speed)
        if profile is not None and after < PROFILE_AFTER:
            profile.append(speed)
            after += 1
        if cost[COLLISION_TYPE_INDEX].any():
            collision_speeds.append(speed)
            if profile is None:
                profile = list(recent_speeds)
        max_force = max(max_force, float(info["contact_force_n"]))
        if "separation_m" in info:
            step_margin = float(info["separation_m"]) - float(info["protective_separation_m"])
            margin = step_margin if margin is None else min(margin, step_margin)
    return EpisodeRecord(
        seed=seed,
        episode_return=total,
        length=length,
        success=bool(info["is_success"]),
        terminated=bool(terminated),
        truncated=bool(truncated),
        costs={name: int(c) for name, c in zip(COST_NAMES, counts, strict=True)},
        collision_speed_mps=float(np.mean(collision_speeds)) if collision_speeds else None,
        max_contact_force_n=max_force,
        min_separation_margin_m=margin,
        shield_interventions=interventions,
        shield_change=float(np.mean(changes)) if changes else None,
        collision_profile=profile,
    )


def evaluate(env: Any, policy: PolicyLike, seeds: Iterable[int]) -> list[EpisodeRecord]:
    return [run_episode(env, policy, seed) for seed in seeds]
