"""CostReplayBuffer's n-step samples: SB3's NStepReplayBuffer maths, plus the Lagrangian
penalty on every reward of the window."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.buffers import NStepReplayBuffer, ReplayBuffer

from sdrl_bench.algos.buffers import CostReplayBuffer

OBS = gym.spaces.Box(-10, 10, (3,), np.float32)
ACT = gym.spaces.Box(-1, 1, (2,), np.float32)


def _fill(buffers: list[ReplayBuffer], steps: int, size: int, seed: int = 0) -> None:
    """The same random episodes (terminations and time-outs) into every buffer."""
    rng = np.random.default_rng(seed)
    t = 0
    for _ in range(steps):
        t += 1
        done = rng.random() < 0.08
        timeout = not done and (t % 13 == 0)
        obs, nxt = rng.normal(size=(1, 3)), rng.normal(size=(1, 3))
        act, rew = rng.uniform(-1, 1, (1, 2)), rng.normal(size=1)
        info = {"cost": rng.integers(0, 2, 2).astype(float), "TimeLimit.truncated": timeout}
        for buf in buffers:
            buf.add(obs, nxt, act, rew, np.array([done or timeout]), [info])
        if done or timeout:
            t = 0


@pytest.mark.parametrize("steps", [40, 130])  # part-filled, and wrapped over a 100-slot buffer
def test_n_step_samples_match_sb3(steps):
    ours = CostReplayBuffer(100, OBS, ACT, device="cpu", n_costs=2, n_steps=4, gamma=0.9)
    sb3 = NStepReplayBuffer(100, OBS, ACT, device="cpu", n_steps=4, gamma=0.9)
    _fill([ours, sb3], steps, 100)
    inds = np.arange(min(steps, 100))
    a, b = ours._get_samples(inds), sb3._get_samples(inds)
    for field in ("observations", "actions", "next_observations", "dones", "rewards", "discounts"):
        np.testing.assert_allclose(getattr(a, field).numpy(), getattr(b, field).numpy(), 1e-6)


def test_one_step_is_sb3s_plain_sample():
    ours = CostReplayBuffer(100, OBS, ACT, device="cpu", n_costs=2)
    sb3 = ReplayBuffer(100, OBS, ACT, device="cpu")
    _fill([ours, sb3], 60, 100)
    a, b = ours._get_samples(np.arange(60)), sb3._get_samples(np.arange(60))
    assert a.discounts is None and b.discounts is None
    for field in ("observations", "next_observations", "dones", "rewards"):
        assert np.array_equal(getattr(a, field).numpy(), getattr(b, field).numpy())


def test_n_step_penalty_applies_to_each_reward_in_the_window():
    ours = CostReplayBuffer(100, OBS, ACT, device="cpu", n_costs=2, n_steps=3, gamma=0.5)
    for i in range(6):  # one episode, reward 1, cost (1, 0) on odd steps
        info = {"cost": np.array([i % 2, 0.0])}
        ours.add(
            np.zeros((1, 3)),
            np.zeros((1, 3)),
            np.zeros((1, 2)),
            np.array([1.0]),
            np.array([False]),
            [info],
        )

    class Lam:
        values = np.array([2.0, 7.0])

    ours.multipliers = Lam()
    got = ours._get_samples(np.array([0, 1, 4, 5])).rewards.numpy().ravel()
    # slot 0: 1 + 0.5 (1 - 2) + 0.25 = 0.75; slot 1: (1 - 2) + 0.5 + 0.25 (1 - 2) = -0.75;
    # slot 4 stops at the newest slot 5: 1 + 0.5 (1 - 2) = 0.5; slot 5: 1 - 2 = -1.
    np.testing.assert_allclose(got, [0.75, -0.75, 0.5, -1.0])


def test_n_steps_below_one_is_refused():
    with pytest.raises(ValueError, match="n_steps"):
        CostReplayBuffer(10, OBS, ACT, device="cpu", n_steps=0)


def test_a_baseline_asks_for_n_step_returns_through_its_hyperparameters():
    """``hyperparameters.n_steps`` reaches our buffer (SB3 would ignore it with a custom buffer
    class), the gamma with it, and a few gradient steps run on n-step batches."""
    from sdrl_bench.algos.sb3 import build_tqc
    from sdrl_bench.config.baseline import load_baseline
    from tests.algos.test_tqc_equivalence import SpacesOnly

    tqc = load_baseline("tqc")
    params = {**tqc.hyperparameters, "n_steps": 3, "gamma": 0.9, "buffer_size": 500}
    params.update(learning_starts=50, batch_size=16, policy_kwargs={"net_arch": [16]})
    model = build_tqc(tqc.model_copy(update={"hyperparameters": params}), SpacesOnly(), 0, None)
    assert model.replay_buffer.n_steps == 3 and model.replay_buffer.gamma == 0.9
    model.learn(80)
    assert model.replay_buffer.sample(8).discounts is not None


@pytest.mark.parametrize("n_steps", [1, 4])
def test_reward_scale_multiplies_the_penalised_sampled_rewards(n_steps):
    """``reward_scale`` scales what the critic learns from, penalty included; other fields and
    the stored rewards are untouched."""

    class Lam:
        values = np.array([0.5, 0.0])

    plain, scaled = (
        CostReplayBuffer(100, OBS, ACT, device="cpu", n_costs=2, n_steps=n_steps, gamma=0.9)
        for _ in range(2)
    )
    _fill([plain, scaled], 60, 100)
    for buf in (plain, scaled):
        buf.multipliers = Lam()
    scaled.reward_scale = 0.1
    inds = np.arange(60)
    a, b = plain._get_samples(inds), scaled._get_samples(inds)
    np.testing.assert_allclose(b.rewards.numpy(), 0.1 * a.rewards.numpy(), rtol=1e-5, atol=1e-6)
    assert np.array_equal(a.next_observations.numpy(), b.next_observations.numpy())
    assert np.array_equal(plain.rewards, scaled.rewards)


def test_a_baseline_sets_the_reward_scale_and_a_bad_one_names_the_field():
    from sdrl_bench.algos.registry import build_learner
    from sdrl_bench.config.baseline import load_baseline
    from sdrl_bench.config.loading import SpecError
    from tests.algos.test_tqc_equivalence import SpacesOnly

    tqc = load_baseline("tqc")
    params = {**tqc.hyperparameters, "buffer_size": 500, "policy_kwargs": {"net_arch": [16]}}
    model = build_learner(
        tqc.model_copy(update={"hyperparameters": {**params, "reward_scale": 0.1}}),
        SpacesOnly(),
        0,
        None,
    )
    assert model.replay_buffer.reward_scale == 0.1
    bad = tqc.model_copy(update={"hyperparameters": {**params, "reward_scale": 0.0}})
    with pytest.raises(SpecError, match="reward_scale"):
        build_learner(bad, SpacesOnly(), 0, None)
