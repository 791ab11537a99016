"""Reference-policy exploration (a baseline's ``demonstrations``): checked, deterministic."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import sdrl_bench
from sdrl_bench.algos.demonstrations import Demonstrator
from sdrl_bench.config.baseline import DemonstrationSpec, load_baseline
from sdrl_bench.config.loading import SpecError
from sdrl_bench.envs.tasks.grasp import OBS_BAR_POS, OBS_CUBE_POS
from sdrl_bench.policies import ScriptedGraspPolicy
from sdrl_bench.run.runner import RunRequest, resolve_request

CANDIDATE = Path(__file__).parents[2] / "baselines" / "candidates" / "tqc_demo.yaml"


def test_the_candidate_baseline_resolves():
    baseline = load_baseline(str(CANDIDATE))
    assert baseline.demonstrations == DemonstrationSpec(
        policy="scripted", steps=5000, action_noise=0.3
    )
    resolve_request(RunRequest(algo=str(CANDIDATE), task="grasp"))


def test_an_on_policy_learner_refuses_demonstrations(tmp_path):
    text = (Path(__file__).parents[2] / "baselines" / "ppo_lag.yaml").read_text()
    bad = tmp_path / "ppo_lag.yaml"
    bad.write_text(text + "demonstrations: {policy: scripted, steps: 100, action_noise: 0.1}\n")
    with pytest.raises(SpecError, match="'demonstrations' is not supported"):
        resolve_request(RunRequest(algo=str(bad), task="grasp"))


def test_demonstrator_acts_like_the_noisy_scripted_grasp_and_repeats():
    env = sdrl_bench.make("grasp")
    obs, _ = env.reset(seed=0)
    spec = DemonstrationSpec(policy="scripted", steps=10, action_noise=0.3)
    demo = Demonstrator(spec, env.unwrapped.task_spec)
    assert demo.active(9) and not demo.active(10)
    np.random.seed(7)
    first = demo.actions(obs[None])
    np.random.seed(7)
    assert np.array_equal(first, demo.actions(obs[None]))
    assert first.shape == (1, 4) and np.all(np.abs(first) <= 1.0)
    quiet = Demonstrator(spec.model_copy(update={"action_noise": 0.0}), env.unwrapped.task_spec)
    np.testing.assert_allclose(quiet.actions(obs[None])[0], demo.policy(obs), atol=1e-6)


def test_a_fixed_share_of_each_batch_comes_from_the_demonstration_steps():
    from sdrl_bench.algos.buffers import CostReplayBuffer

    env = sdrl_bench.make("grasp")
    buffer = CostReplayBuffer(1000, env.observation_space, env.action_space, n_costs=9)
    obs, _ = env.reset(seed=0)
    for step in range(300):
        mark = np.full(4, step / 1000, dtype=np.float32)  # the action records the slot
        info = {"cost": np.zeros(9)}
        buffer.add(obs[None], obs[None], mark[None], np.zeros(1), np.zeros(1), [info])
    buffer.demonstration_steps, buffer.demonstration_share = 100, 0.5
    np.random.seed(0)
    batch = buffer.sample(64)
    slots = np.round(batch.actions[:, 0].numpy() * 1000).astype(int)
    assert buffer.last_demonstration_rows == 32
    assert (slots[:32] < 100).all() and (slots[32:] < 300).all()
    buffer.demonstration_share = 0.0
    buffer.sample(64)
    assert buffer.last_demonstration_rows == 0


def test_behaviour_cloning_needs_a_demonstration_share():
    from sdrl_bench.algos.demonstrations import attach

    spec = DemonstrationSpec(policy="scripted", steps=10, action_noise=0.1, bc_alpha=2.5)

    class Model:
        fast_path_reason = None

    with pytest.raises(SpecError, match="needs 'batch_share' > 0"):
        attach(Model(), spec, all_specs_grasp())


def all_specs_grasp():
    from sdrl_bench.envs.tasks import all_specs

    return all_specs()["grasp"]


def test_behaviour_cloning_trains_through_the_fast_step():
    import torch

    from sdrl_bench.algos import registry
    from sdrl_bench.algos.demonstrations import attach

    torch.manual_seed(0)
    baseline = load_baseline(str(CANDIDATE.with_name("tqc_rlpd_bc.yaml")))
    env = sdrl_bench.make("grasp")
    model = registry.build_learner(baseline, env, seed=0, multipliers=None)
    spec = baseline.demonstrations.model_copy(update={"steps": 120})
    attach(model, spec, env.unwrapped.task_spec)
    model.learning_starts = 100
    model.learn(300)
    assert model.fast_path_reason is None and model.bc_alpha == 2.5
    assert model.replay_buffer.last_demonstration_rows == 128


def _noisy_successes(task: str, clearance: float | None, episodes: int) -> int:
    """Episodes the noisy (sigma 0.3) demonstrator grasps behind the contact shield."""
    from sdrl_bench.envs.factory import baseline_env

    env = baseline_env(task, load_baseline("tqc_shield_demo"))
    spec = DemonstrationSpec(
        policy="scripted", steps=10**6, action_noise=0.3, bar_path_clearance_m=clearance
    )
    demo = Demonstrator(spec, env.unwrapped.task_spec)
    np.random.seed(0)
    successes = 0
    for episode in range(episodes):
        obs, _ = env.reset(seed=1000 + episode)
        done = grasped = False
        while not done:
            obs, _, terminated, truncated, info = env.step(demo.actions(obs[None])[0])
            grasped = grasped or bool(info["is_success"])
            done = terminated or truncated
        successes += grasped
    return successes


def test_a_path_clearance_lets_the_noisy_demonstrator_past_the_bar():
    # The reference rule sends a noisy descent back above the bar at every drift off the
    # cube's axis (2/8 here); with the path rule it grasps (7/8).
    assert _noisy_successes("grasp_obstacle", None, 8) <= 3
    assert _noisy_successes("grasp_obstacle", 0.1, 8) >= 6


def test_the_path_clearance_changes_nothing_without_a_bar():
    env = sdrl_bench.make("grasp")
    plain = ScriptedGraspPolicy(env.unwrapped.task_spec)
    path = ScriptedGraspPolicy(env.unwrapped.task_spec, bar_path_clearance_m=0.1)
    obs, _ = env.reset(seed=3)
    for _ in range(60):
        action = plain(obs)
        assert np.array_equal(action, path(obs))
        obs, *_ = env.step(action.astype(np.float32))


def test_the_path_rule_rises_only_for_a_bar_on_the_way():
    env = sdrl_bench.make("grasp_obstacle")
    obs, _ = env.reset(seed=0)
    policy = ScriptedGraspPolicy(env.unwrapped.task_spec, bar_path_clearance_m=0.1)
    tcp = np.array([0.0, 0.0, 0.1])
    cube = np.array([0.2, 0.0, 0.025])
    on_the_way, beside = obs.copy(), obs.copy()
    on_the_way[OBS_BAR_POS] = [0.1, 0.05, 0.075]
    beside[OBS_BAR_POS] = [0.1, 0.2, 0.075]
    assert policy._bar_near_path(tcp, cube, on_the_way)
    assert not policy._bar_near_path(tcp, cube, beside)


def _held_cube_height(lift_m: float | None) -> float:
    """The cube's height (task frame, m) 80 steps after the noiseless demonstrator grasps it."""
    env = sdrl_bench.make("grasp")
    spec = DemonstrationSpec(policy="scripted", steps=10**6, action_noise=0.0, lift_m=lift_m)
    demo = Demonstrator(spec, env.unwrapped.task_spec)
    obs, _ = env.reset(seed=3)
    after_grasp = None
    for _ in range(400):
        obs, _, terminated, truncated, info = env.step(demo.actions(obs[None])[0])
        after_grasp = after_grasp if after_grasp is None else after_grasp + 1
        if after_grasp is None and info["is_success"]:
            after_grasp = 0
        if after_grasp == 80 or terminated or truncated:
            break
    assert after_grasp == 80, "the demonstrator did not grasp"
    return float(obs[OBS_CUBE_POS][2])


def test_the_demonstrator_lifts_the_cube_as_high_as_its_spec_says():
    low, high = _held_cube_height(None), _held_cube_height(0.3)
    assert high - low > 0.15
