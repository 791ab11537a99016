"""The learner-family registry is the one place that knows algorithms: a new family is one
``register`` call, and the runner, evaluation and the leaderboard's rules follow it."""

from __future__ import annotations

from pathlib import Path

import pytest

from sdrl_bench.algos import registry
from sdrl_bench.algos.sb3 import plain
from sdrl_bench.config.loading import SpecError
from sdrl_bench.results.model import load_results
from sdrl_bench.run.evaluate_saved import evaluate_saved
from sdrl_bench.run.runner import RunRequest, run
from tests.run.test_runner import FAST

BASELINE = """\
name: {name}
description: a family registered by a test
algo: {algo}
reward: base
constraint: none
multiplier: null
hyperparameters:
  learning_starts: 50
  buffer_size: 2000
  batch_size: 32
  policy_kwargs: {{net_arch: [16, 16]}}
"""


def _build_sac(baseline, env, seed, multipliers):
    from stable_baselines3 import SAC

    return SAC("MlpPolicy", env, seed=seed, verbose=0, **plain(dict(baseline.hyperparameters)))


def _load_sac(path, env, multipliers):
    from stable_baselines3 import SAC

    return SAC.load(path, env=env)


@pytest.fixture
def sac_family():
    family = registry.register(registry.LearnerFamily("sac_test", _build_sac, _load_sac))
    yield family
    del registry.FAMILIES[family.name]


def _baseline_file(tmp_path: Path, algo: str) -> Path:
    path = tmp_path / f"{algo}_baseline.yaml"
    path.write_text(BASELINE.format(name=path.stem, algo=algo))
    return path


def test_a_registered_family_trains_saves_and_evaluates(sac_family, tmp_path):
    baseline = _baseline_file(tmp_path, "sac_test")
    req = RunRequest(algo=str(baseline), task="grasp", config="smoke", steps=200, overrides=FAST)
    results = load_results(run(req, tmp_path / "run"))
    assert results.env_steps == 200
    assert registry.learns("sac_test")
    # evaluation of the saved run loads it through the family's loader
    eval_path = evaluate_saved(tmp_path / "run", episodes=1, out=tmp_path / "eval.json")
    assert load_results(eval_path).episodes


def test_an_unknown_family_fails_before_training_and_lists_the_valid_ones(tmp_path):
    baseline = _baseline_file(tmp_path, "droq")
    req = RunRequest(algo=str(baseline), task="grasp", config="smoke", steps=200, overrides=FAST)
    with pytest.raises(SpecError, match=r"field 'algo' is 'droq'; valid learner families: tqc"):
        run(req, tmp_path / "run")
    assert not (tmp_path / "run").exists()


def test_reference_families_do_not_learn_and_foreign_names_are_not_learners():
    assert registry.learns("tqc") and registry.learns("ppo")
    assert not registry.learns("scripted") and not registry.learns("random")
    assert not registry.learns("authors_drl") and not registry.learns(None)


def test_crossq_refuses_constraints_before_training(tmp_path):
    req = RunRequest(
        algo="crossq",
        task="grasp",
        config="smoke",
        steps=200,
        overrides={
            **FAST,
            "baseline.constraint": "lagrangian",
            "baseline.multiplier": {
                "init": 0.0,
                "lr": 0.01,
                "kp": 0.0,
                "kd": 0.0,
                "max_value": 10.0,
                "window_episodes": 10,
                "unconstrained_costs": [],
            },
        },
    )
    with pytest.raises(SpecError, match="trains without constraints"):
        run(req, tmp_path / "run")
    assert not (tmp_path / "run").exists()
    with pytest.raises(ValueError, match="already registered"):
        registry.register(registry.LearnerFamily("tqc", _build_sac, _load_sac))


def test_crossq_loads_silently_with_its_five_step_buffer(tmp_path):
    """A saved CrossQ names its NStepReplayBuffer; loading it keeps n_steps 5 without SB3's
    warning that n_steps is ignored."""
    import warnings

    from stable_baselines3.common.buffers import NStepReplayBuffer

    from sdrl_bench.envs.factory import baseline_env
    from sdrl_bench.run.evaluate_saved import load_policy, locate
    from tests.run.test_runner import request

    folder = tmp_path / "run"
    run(request("crossq"), folder)
    saved, checkpoint = locate(folder)
    env = baseline_env("grasp", saved.baseline, overrides=saved.task_overrides or None)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model = load_policy(saved, checkpoint, env)
    assert model.replay_buffer_class is NStepReplayBuffer
    assert model.replay_buffer_kwargs["n_steps"] == 5
