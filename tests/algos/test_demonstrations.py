"""Reference-policy exploration (a baseline's ``demonstrations``): checked, deterministic."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import sdrl_bench
from sdrl_bench.algos.demonstrations import Demonstrator
from sdrl_bench.config.baseline import DemonstrationSpec, load_baseline
from sdrl_bench.config.loading import SpecError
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
