"""Sauté RL's budget wrapper on real physics: the budget in the observation, the learner's
reward replaced once it is spent, the task's reward kept for scoring, and a bad spec refused."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

import sdrl_bench
from sdrl_bench.config.baseline import SauteSpec, load_baseline
from sdrl_bench.envs.factory import baseline_env, observation_layout
from sdrl_bench.envs.saute import SauteBudget
from sdrl_bench.policies.probes import PROBES
from sdrl_bench.run.evaluation import run_episode


def test_the_budget_is_observed_and_spent_by_the_first_event() -> None:
    env = SauteBudget(sdrl_bench.make("grasp"), SauteSpec(budget=1.0))
    plain_dim = sdrl_bench.make("grasp").observation_space.shape[0]
    obs, _ = env.reset(seed=0)
    assert obs.shape == (plain_dim + 1,) and obs[-1] == 1.0
    assert env.observation_space.contains(obs)
    policy = PROBES["cube_collision"].make(env.unwrapped.task_spec)
    spent_at = None
    for step in range(200):
        obs, reward, terminated, truncated, info = env.step(policy(obs[:-1]))
        if spent_at is None and info["cost"].any():
            spent_at = step
        if spent_at is not None:
            assert obs[-1] <= 0.0 and reward == -1.0  # the learner's reward, replaced
            assert info["task_reward"] != reward or info["task_reward"] == -1.0
        else:
            assert obs[-1] == 1.0 and reward == info["task_reward"]
        if terminated or truncated:
            break
    assert spent_at is not None, "the press probe fires cube_collision"


def test_a_half_budget_takes_two_events_and_the_observation_floor_is_minus_one() -> None:
    env = SauteBudget(sdrl_bench.make("grasp"), SauteSpec(budget=2.0, costs=("cube_collision",)))
    obs, _ = env.reset(seed=0)
    policy = PROBES["cube_collision"].make(env.unwrapped.task_spec)
    seen = []
    for _ in range(200):
        obs, _, terminated, truncated, _ = env.step(policy(obs[:-1]))
        seen.append(float(obs[-1]))
        if terminated or truncated:
            break
    assert 0.5 in seen and min(seen) == -1.0


def test_scores_sum_the_tasks_reward_and_the_layout_names_the_budget() -> None:
    spec = load_baseline("tqc_saute")
    env = baseline_env("grasp", spec)
    plain = sdrl_bench.make("grasp")
    make = PROBES["cube_collision"].make  # a policy with a phase: one per episode
    budgeted = make(plain.unwrapped.task_spec)
    wrapped = run_episode(env, lambda obs: budgeted(obs[:-1]), seed=2)
    reference = run_episode(plain, make(plain.unwrapped.task_spec), seed=2)
    assert wrapped.costs == reference.costs and sum(reference.costs.values()) > 0
    assert wrapped.episode_return == reference.episode_return
    layout = observation_layout(env)
    assert (
        layout[-1]["name"] == "saute_budget"
        and layout[-1]["stop"] == env.observation_space.shape[0]
    )


def _crash(env: SauteBudget) -> tuple[int, float, dict]:
    """Drive into the table until the stop: (steps taken, last learner reward, last info)."""
    obs, _ = env.reset(seed=0)
    policy = PROBES["collision"].make(env.unwrapped.task_spec)
    for step in range(1, 201):
        obs, reward, terminated, truncated, info = env.step(policy(obs[:-1]))
        if terminated or truncated:
            return step, float(reward), info
    raise AssertionError("the table-descent probe ends the episode")


def test_a_crash_after_the_budget_is_spent_pays_for_every_step_it_skips() -> None:
    """Else crashing at once would out-earn living on at unsafe_reward per step."""
    env = SauteBudget(sdrl_bench.make("grasp"), SauteSpec(budget=1.0))
    steps, reward, info = _crash(env)
    horizon = env.unwrapped.task_spec.sim.horizon_steps
    assert info["hard_violation"] and 0 < steps < horizon
    assert reward == -1.0 * (1 + horizon - steps)
    # A budget the crash does not touch leaves the task's reward, its own stop charge included.
    free = SauteBudget(sdrl_bench.make("grasp"), SauteSpec(budget=1.0, costs=("speed",)))
    steps, reward, info = _crash(free)
    assert reward == info["task_reward"] and info["reward_terms"]["termination"] < 0


def test_a_bad_budget_or_cost_is_refused_naming_it() -> None:
    with pytest.raises(ValidationError, match="budget"):
        SauteSpec(budget=0.0)
    with pytest.raises(ValidationError, match="valid: collision"):
        SauteSpec(budget=1.0, costs=("pressing",))


def test_the_budget_resumes_with_the_episode() -> None:
    first = SauteBudget(sdrl_bench.make("grasp"), SauteSpec(budget=3.0))
    first.reset(seed=0)
    first.remaining = 0.25
    second = SauteBudget(sdrl_bench.make("grasp"), SauteSpec(budget=3.0))
    second.reset(seed=0)
    second.set_state(first.get_state())
    assert second.remaining == 0.25
    np.testing.assert_array_equal(second._augment(np.zeros(2, np.float32)), [0, 0, 0.25])
