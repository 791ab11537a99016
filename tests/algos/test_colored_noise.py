"""Colored (pink) exploration noise: its statistics, and the TQC behaviour policy that uses it."""

from __future__ import annotations

import copy

import gymnasium as gym
import numpy as np
import pytest
import torch as th

from sdrl_bench.algos.colored_noise import ColoredActionNoise
from sdrl_bench.algos.sb3 import build_tqc
from sdrl_bench.config.baseline import BaselineSpec
from sdrl_bench.config.cost_names import COST_NAMES


class Drift(gym.Env):
    """A point that moves by the action; 30-step episodes; zero reward and costs."""

    observation_space = gym.spaces.Box(-np.inf, np.inf, (3,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._pos, self._t = np.zeros(2), 0
        return self._obs(), {}

    def _obs(self):
        return np.array([*self._pos, self._t / 30], np.float32)

    def step(self, action):
        self._pos, self._t = self._pos + action, self._t + 1
        info = {"cost": np.zeros(len(COST_NAMES))}
        return self._obs(), 0.0, False, self._t >= 30, info


def _lag1(x: np.ndarray) -> float:
    return float(np.corrcoef(x[:-1], x[1:])[0, 1])


@pytest.mark.parametrize(("beta", "low", "high"), [(0.0, -0.1, 0.1), (1.0, 0.4, 0.9)])
def test_draws_are_standard_normal_with_the_colour_correlation(beta, low, high):
    noise = ColoredActionNoise(beta, action_dim=2, sequence_steps=200, seed=0)
    episodes = []
    for _ in range(50):
        episodes.append(np.stack([noise()[0] for _ in range(200)]))
        noise.reset()
    draws = np.stack(episodes)  # (episode, step, dim)
    assert abs(draws.mean()) < 0.15 and 0.8 < draws.std() < 1.1
    lag1 = np.mean([_lag1(e[:, d]) for e in draws for d in range(2)])
    assert low < lag1 < high


def test_sequences_are_seeded_renewed_on_reset_and_when_exhausted():
    a, b = (ColoredActionNoise(1.0, 2, 5, n_envs=2, seed=3) for _ in range(2))
    first = np.stack([a() for _ in range(5)])
    assert np.array_equal(first, np.stack([b() for _ in range(5)]))
    assert first.shape == (5, 2, 2)
    after_exhaustion = a()  # a sixth step draws a new sequence
    b.reset()
    assert np.array_equal(after_exhaustion, b())
    c = ColoredActionNoise(1.0, 2, 5, n_envs=2, seed=3)
    c()
    c.reset(indices=[1])  # only env 1 restarts
    assert np.array_equal(c()[0], first[1, 0])
    with pytest.raises(ValueError, match="beta"):
        ColoredActionNoise(-1.0, 2, 5)


def _baseline(**hyper) -> BaselineSpec:
    params = {
        "learning_starts": 5,
        "batch_size": 8,
        "buffer_size": 500,
        "policy_kwargs": {"net_arch": [16], "n_critics": 2, "n_quantiles": 5},
        **hyper,
    }
    return BaselineSpec.model_validate(
        {
            "name": "t",
            "description": "t",
            "algo": "tqc",
            "reward": "base",
            "constraint": "none",
            "multiplier": None,
            "hyperparameters": params,
        }
    )


def test_tqc_explores_with_the_colored_draws_in_place_of_white_ones():
    model = build_tqc(_baseline(noise_color=1.0), Drift(), seed=0, multipliers=None)
    noise = model.action_noise
    assert isinstance(noise, ColoredActionNoise) and noise.beta == 1.0
    model.learn(total_timesteps=40)  # past learning_starts, across an episode boundary
    twin = copy.deepcopy(noise)
    action, buffer_action = model._sample_action(5, noise, 1)
    obs, _ = model.policy.obs_to_tensor(model._last_obs)
    with th.no_grad():
        mean, log_std, _ = model.actor.get_action_dist_params(obs)
    expected = np.tanh(mean.numpy() + np.exp(log_std.numpy()) * twin())
    np.testing.assert_allclose(action, expected, rtol=1e-5, atol=1e-6)
    assert np.array_equal(action, buffer_action)
    white = build_tqc(_baseline(), Drift(), seed=0, multipliers=None)
    assert white.action_noise is None


def test_negative_noise_colour_names_the_field():
    from sdrl_bench.algos.registry import build_learner
    from sdrl_bench.config.loading import SpecError

    with pytest.raises(SpecError, match=r"hyperparameters.*noise_color"):
        build_learner(_baseline(noise_color=-0.5), Drift(), seed=0, multipliers=None)
