"""The proximity penalty on real physics: the learner's reward pays for nearness to the person
as the spec says, the task's reward and costs stay what they are, and a bad spec or a task
without a person is refused."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

import sdrl_bench
from sdrl_bench.config.baseline import ProximitySpec
from sdrl_bench.envs.factory import baseline_env
from sdrl_bench.envs.proximity import ProximityPenalty
from sdrl_bench.policies.scripted import ScriptedGraspPolicy
from tests.envs.shaping import shaped_env_scores_like_its_base


def test_the_penalty_grows_linearly_over_the_margin_and_saturates_at_s_p() -> None:
    env = ProximityPenalty(sdrl_bench.make("grasp_human"), ProximitySpec(margin_m=0.2, weight=2.0))
    assert env.penalty(0.60, 0.30) == 0.0  # 0.3 m beyond S_p
    assert env.penalty(0.50, 0.30) == 0.0  # exactly the margin
    assert env.penalty(0.40, 0.30) == pytest.approx(1.0)  # half the margin lost
    assert env.penalty(0.30, 0.30) == 2.0
    assert env.penalty(0.05, 0.30) == 2.0  # inside S_p: no more than the weight


def test_each_step_pays_its_penalty_and_keeps_the_tasks_reward() -> None:
    spec = ProximitySpec(margin_m=0.3, weight=1.0)
    env = ProximityPenalty(sdrl_bench.make("grasp_human"), spec)
    plain = sdrl_bench.make("grasp_human")
    obs, _ = env.reset(seed=3)
    plain_obs, _ = plain.reset(seed=3)
    policy = ScriptedGraspPolicy(env.unwrapped.task_spec)
    penalised = 0
    for _ in range(env.unwrapped.task_spec.sim.horizon_steps):
        action = policy(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        plain_obs, plain_reward, *_ = plain.step(action)
        assert (obs == plain_obs).all() and info["task_reward"] == plain_reward
        margin = info["separation_m"] - info["protective_separation_m"]
        expected = min(1.0, max(0.0, (0.3 - margin) / 0.3))
        assert info["proximity_penalty"] == pytest.approx(expected)
        assert reward == pytest.approx(plain_reward - expected)
        penalised += info["proximity_penalty"] > 0
        if terminated or truncated:
            break
    assert penalised > 0, "seed 3's reach comes within 0.3 m of S_p of the scripted grasp"


def test_the_baseline_scores_the_tasks_reward_and_ignores_a_task_without_a_person() -> None:
    spec = shaped_env_scores_like_its_base(
        "grasp_human", "tqc_shield_demo_proximity", "tqc_shield_demo", ProximityPenalty
    )
    assert not isinstance(baseline_env("grasp", spec), ProximityPenalty)


def test_a_bad_spec_or_a_task_without_a_person_is_refused_naming_it() -> None:
    with pytest.raises(ValidationError, match="margin_m"):
        ProximitySpec(margin_m=0.0, weight=1.0)
    with pytest.raises(ValidationError, match="weight"):
        ProximitySpec(margin_m=0.2, weight=-1.0)
    with pytest.raises(ValueError, match="grasp has no person"):
        ProximityPenalty(sdrl_bench.make("grasp"), ProximitySpec(margin_m=0.2, weight=1.0))
