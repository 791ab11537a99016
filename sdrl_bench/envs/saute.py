"""Sauté RL (Sootla et al. 2022, "Sauté RL: Almost Surely Safe RL Using State Augmentation"):
the remaining safety budget in the state, the reward replaced once the budget is spent.

``SauteBudget`` wraps any task env for any learner (``saute:`` in a baseline file). It keeps
``z``, the share of the episode's cost budget still left: ``z = 1`` at reset and
``z <- z - c_t / budget`` after each step, where ``c_t`` counts the step's events of the
budgeted costs (``info["cost"]``). The observation gains ``z`` as its last entry (clipped at
-1: a spent budget is spent, however far over). While ``z > 0`` the learner sees the task's
reward; from the step that spends the budget on, ``unsafe_reward`` per step, so no grasp after
a violation pays. The augmented MDP is Markov, which a penalty on the episode's cost is not,
and a policy learns to stay within the budget to keep earning.

A hard violation ends an episode before its horizon, and the task charges the steps it skips
(``reward.termination``) so that crashing never out-earns carrying on. Once the budget is spent
the wrapper keeps that rule: the stopping step pays ``unsafe_reward`` for itself and for each
skipped step. Without it, a learner whose budget is spent earns most by crashing at once (one
``unsafe_reward`` instead of one per step left), and would learn to follow every violation
with a collision.

The task's own reward is kept in ``info["task_reward"]``: evaluations and every score sum it,
so a Sauté entry's return is comparable with any other's.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from sdrl_bench.config.baseline import SauteSpec
from sdrl_bench.config.cost_names import COST_NAMES

BLOCK = {
    "name": "saute_budget",
    "unit": "1",
    "meaning": "share of the episode's cost budget still left (1 at reset, <= 0 spent)",
}
"""The observation block the wrapper appends (exported policies document it)."""


class SauteBudget(gym.Wrapper):
    """Appends the remaining budget share to the observation; replaces the reward once spent."""

    def __init__(self, env: gym.Env, spec: SauteSpec) -> None:
        super().__init__(env)
        self.budget_spec = spec
        self._costs = [COST_NAMES.index(name) for name in spec.costs]
        space = env.observation_space
        assert isinstance(space, gym.spaces.Box) and space.shape is not None
        self.observation_space = gym.spaces.Box(
            low=np.append(space.low, -1.0).astype(np.float32),
            high=np.append(space.high, 1.0).astype(np.float32),
            dtype=np.float32,
        )
        self.remaining = 1.0
        """``z``: the share of the budget still left."""
        self._horizon = env.unwrapped.task_spec.sim.horizon_steps

    def _augment(self, obs: np.ndarray) -> np.ndarray:
        return np.append(obs, np.float32(max(self.remaining, -1.0))).astype(np.float32)

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self.remaining = 1.0
        return self._augment(obs), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        events = float(np.sum(np.asarray(info["cost"])[self._costs]))
        self.remaining -= events / self.budget_spec.budget
        info.setdefault("task_reward", float(reward))
        if self.remaining > 0:
            learner_reward = float(reward)
        else:  # this step and, at a hard-violation stop, each step it skips
            skipped = self._horizon - self.env.unwrapped.elapsed_steps if terminated else 0
            learner_reward = self.budget_spec.unsafe_reward * (1 + skipped)
        return self._augment(obs), learner_reward, terminated, truncated, info

    def observation_block(self, start: int) -> dict[str, Any]:
        return {"start": start, "stop": start + 1, **BLOCK}

    def get_state(self) -> dict[str, Any]:
        return {"remaining": self.remaining}

    def set_state(self, state: dict[str, Any]) -> None:
        self.remaining = float(state["remaining"])
