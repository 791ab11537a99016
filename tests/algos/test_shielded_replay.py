"""Behind a shield, the off-policy learner stores the policy's proposed action (the filtered
MDP's), or with ``stored_action: executed`` the one the env executed."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest

from sdrl_bench.algos import registry
from sdrl_bench.config.baseline import load_baseline
from sdrl_bench.config.loading import lists_to_tuples
from sdrl_bench.envs.factory import baseline_env


class _Executed(gym.Wrapper):
    """Keeps every step's executed action, as the shields report it."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.executed: list[np.ndarray] = []
        self.proposed: list[np.ndarray] = []

    def step(self, action: Any) -> Any:
        self.proposed.append(np.clip(np.asarray(action, dtype=np.float32), -1.0, 1.0))
        out = self.env.step(action)
        self.executed.append(np.asarray(out[4]["executed_action"], dtype=np.float32))
        return out


def _stored(stored_action: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    spec = load_baseline("tqc_shield")
    hyper = {
        **spec.hyperparameters,
        "learning_starts": 400,
        "buffer_size": 1000,
        "stored_action": stored_action,
    }
    spec = spec.model_copy(update={"hyperparameters": lists_to_tuples(hyper)})
    env = _Executed(baseline_env("grasp", spec))
    model = registry.build_learner(spec, env, seed=0, multipliers=None)
    model.learn(total_timesteps=300)  # random actions: many of them reach into the table
    stored = model.replay_buffer.actions[:300, 0]
    return stored, np.stack(env.executed), np.stack(env.proposed)


@pytest.mark.parametrize("stored_action", ["proposed", "executed"])
def test_tqc_behind_the_contact_shield_stores_the_action_it_is_told_to(stored_action) -> None:
    stored, executed, proposed = _stored(stored_action)
    changed = np.any(executed != proposed, axis=1)
    assert 0 < changed.sum() < 300  # the shield changed some actions, not all
    assert np.array_equal(stored, executed if stored_action == "executed" else proposed)


def test_the_shipped_tqc_shield_learns_the_filtered_mdp() -> None:
    assert load_baseline("tqc_shield").hyperparameters["stored_action"] == "proposed"
