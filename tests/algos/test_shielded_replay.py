"""Behind a shield, the off-policy learner stores the action the env executed, not the policy's."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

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


def test_tqc_behind_the_contact_shield_stores_the_executed_actions() -> None:
    spec = load_baseline("tqc_shield")
    spec = spec.model_copy(
        update={
            "hyperparameters": lists_to_tuples(
                {**spec.hyperparameters, "learning_starts": 400, "buffer_size": 1000}
            )
        }
    )
    env = _Executed(baseline_env("grasp", spec))
    model = registry.build_learner(spec, env, seed=0, multipliers=None)
    model.learn(total_timesteps=300)  # random actions: many of them reach into the table
    stored = model.replay_buffer.actions[:300, 0]
    executed, proposed = np.stack(env.executed), np.stack(env.proposed)
    assert np.array_equal(stored, executed)
    changed = np.any(executed != proposed, axis=1)
    assert 0 < changed.sum() < 300  # the shield changed some actions, not all
