"""Builds a baseline's learner (or reference policy) from its spec; one entry per family."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from sdrl_bench.algos.buffers import CostReplayBuffer
from sdrl_bench.algos.lagrange import DualAscent, make_multipliers
from sdrl_bench.config.baseline import BaselineSpec
from sdrl_bench.config.cost_names import COST_NAMES
from sdrl_bench.config.loading import SpecError
from sdrl_bench.config.protocol import Protocol


class LagrangianPenalty(gym.Wrapper):
    """``r - lambda . c`` at collection time, for on-policy learners (PPO-Lagrangian), whose
    data is used once, under the multipliers of the rollout that collected it."""

    def __init__(self, env: gym.Env, multipliers: DualAscent) -> None:
        super().__init__(env)
        self.multipliers = multipliers

    def step(self, action):  # type: ignore[no-untyped-def]
        obs, reward, terminated, truncated, info = self.env.step(action)
        penalty = float(np.dot(self.multipliers.values, info["cost"]))
        return obs, float(reward) - penalty, terminated, truncated, info


def _plain(value: Any) -> Any:
    """Specs hold tuples (frozen); SB3 wants lists (``net_arch``)."""
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


def make_multiplier_state(baseline: BaselineSpec, protocol: Protocol) -> DualAscent | None:
    if baseline.constraint == "none":
        return None
    assert baseline.multiplier is not None
    limits = np.array([protocol.cost_limits[name] for name in COST_NAMES])
    return make_multipliers(baseline.constraint, baseline.multiplier, limits)


def wrap_training_env(env: gym.Env, baseline: BaselineSpec, multipliers: DualAscent | None):
    if baseline.algo == "ppo" and multipliers is not None:
        return LagrangianPenalty(env, multipliers)
    return env


def build_learner(
    baseline: BaselineSpec, env: gym.Env, seed: int, multipliers: DualAscent | None
) -> Any:
    """A fresh SB3 learner with the baseline's hyperparameters (errors name the field)."""
    params = _plain(dict(baseline.hyperparameters))
    try:
        if baseline.algo == "tqc":
            from sdrl_bench.algos.tqc import TQC

            model = TQC(
                "MlpPolicy",
                env,
                seed=seed,
                verbose=0,
                replay_buffer_class=CostReplayBuffer,
                replay_buffer_kwargs={"n_costs": len(COST_NAMES)},
                **params,
            )
            model.replay_buffer.multipliers = multipliers
            return model
        if baseline.algo == "ppo":
            from stable_baselines3 import PPO

            return PPO("MlpPolicy", env, seed=seed, verbose=0, **params)
    except TypeError as err:
        raise SpecError(f"baseline {baseline.name}: field 'hyperparameters': {err}") from None
    raise ValueError(f"baseline {baseline.name} does not learn (algo {baseline.algo})")


def load_learner(baseline: BaselineSpec, path: str, env: gym.Env) -> Any:
    if baseline.algo == "tqc":
        from sdrl_bench.algos.tqc import TQC

        return TQC.load(path, env=env)
    from stable_baselines3 import PPO

    return PPO.load(path, env=env)


def reference_policy(baseline: BaselineSpec, env: gym.Env, seed: int) -> Any:
    from sdrl_bench.policies import RandomPolicy, ScriptedGraspPolicy

    if baseline.algo == "scripted":
        return ScriptedGraspPolicy(env.unwrapped.task_spec, **_plain(baseline.hyperparameters))
    if baseline.algo == "random":
        return RandomPolicy(seed=seed)
    raise ValueError(f"baseline {baseline.name} is a learner, not a reference policy")
