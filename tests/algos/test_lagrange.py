"""Multiplier updates (pure numpy) and the cost-aware replay buffer."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest

from sdrl_bench.algos.buffers import CostReplayBuffer
from sdrl_bench.algos.lagrange import DualAscent, PidLagrangian
from sdrl_bench.config.baseline import MultiplierSpec
from sdrl_bench.config.cost_names import COST_NAMES

SPEC = MultiplierSpec(init=0.0, lr=0.1, kp=0.5, kd=0.5, max_value=10.0, window_episodes=5)
LIMITS = np.array([0.1, 1.0])


@pytest.mark.parametrize("cls", [DualAscent, PidLagrangian])
def test_multiplier_rises_above_the_limit_and_falls_back_to_zero_below(cls):
    mult = cls(SPEC, LIMITS)
    for _ in range(20):
        mult.update(np.array([1.1, 0.0]))  # first cost over its limit by 1.0, second under
    assert mult.values[0] > 1.0 and mult.values[1] == 0.0
    peak = mult.values[0]
    for _ in range(200):
        mult.update(np.array([0.0, 0.0]))
    assert mult.values[0] == 0.0 and peak > 0
    assert (mult.values >= 0).all()


def test_dual_ascent_step_is_lr_times_violation():
    mult = DualAscent(SPEC, LIMITS)
    mult.update(np.array([0.6, 3.0]))
    np.testing.assert_allclose(mult.values, [0.05, 0.2])


def test_pid_reacts_faster_than_plain_ascent():
    plain, pid = DualAscent(SPEC, LIMITS), PidLagrangian(SPEC, LIMITS)
    plain.update(np.array([1.1, 0.0]))
    pid.update(np.array([1.1, 0.0]))
    assert pid.values[0] > plain.values[0]


def test_multiplier_is_capped():
    mult = DualAscent(SPEC, LIMITS)
    for _ in range(1000):
        mult.update(np.array([100.0, 100.0]))
    assert (mult.values == SPEC.max_value).all()


@pytest.mark.parametrize("cls", [DualAscent, PidLagrangian])
def test_multiplier_state_round_trips(cls):
    a = cls(SPEC, LIMITS)
    for c in ([1.0, 2.0], [0.5, 0.0], [3.0, 1.0]):
        a.update(np.array(c))
    b = cls(SPEC, LIMITS)
    b.load_state_dict(a.state_dict())
    assert np.array_equal(a.update(np.array([0.2, 0.2])), b.update(np.array([0.2, 0.2])))


@pytest.mark.parametrize("cls", [DualAscent, PidLagrangian])
def test_an_unconstrained_cost_keeps_a_zero_multiplier_and_the_others_are_unchanged(cls):
    """Leaving a cost out moves nothing else: the constrained multipliers follow the same
    path, bit for bit, as with every cost constrained."""
    names = list(COST_NAMES)
    limits = np.full(len(names), 0.1)
    free = SPEC.model_copy(update={"unconstrained_costs": ("cube_collision",), "init": 1.0})
    full, masked = cls(SPEC.model_copy(update={"init": 1.0}), limits), cls(free, limits)
    cube = names.index("cube_collision")
    assert masked.values[cube] == 0.0
    rng = np.random.default_rng(0)
    for _ in range(50):
        costs = rng.uniform(0, 2, len(names))
        a, b = full.update(costs), masked.update(costs)
        assert b[cube] == 0.0 and a[cube] > 0
        keep = np.arange(len(names)) != cube
        assert np.array_equal(a[keep], b[keep])


def _buffer() -> CostReplayBuffer:
    obs = gym.spaces.Box(-1, 1, (3,), np.float32)
    act = gym.spaces.Box(-1, 1, (2,), np.float32)
    buf = CostReplayBuffer(100, obs, act, device="cpu", n_costs=2)
    for i in range(10):
        buf.add(
            np.zeros((1, 3)),
            np.zeros((1, 3)),
            np.zeros((1, 2)),
            np.array([1.0]),
            np.array([False]),
            [{"cost": np.array([i % 2, 1.0])}],
        )
    return buf


def test_buffer_prices_transitions_with_the_current_multipliers():
    buf = _buffer()
    inds = np.arange(10)
    assert np.allclose(buf._get_samples(inds).rewards.numpy().ravel(), 1.0)

    class Lam:
        values = np.array([2.0, 0.5])

    buf.multipliers = Lam()
    expected = 1.0 - (2.0 * (inds % 2) + 0.5)
    np.testing.assert_allclose(buf._get_samples(inds).rewards.numpy().ravel(), expected)


def test_buffer_pickle_keeps_only_the_filled_part():
    buf = _buffer()
    blob = pickle.dumps(buf)
    restored = pickle.loads(blob)
    assert restored.observations.shape == buf.observations.shape
    assert np.array_equal(restored.costs, buf.costs) and restored.pos == 10
    big = CostReplayBuffer(
        100_000, buf.observation_space, buf.action_space, device="cpu", n_costs=2
    )
    assert len(pickle.dumps(big)) < 100_000  # empty 100k-slot buffer: no arrays of zeros
