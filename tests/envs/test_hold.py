"""The hold-height bonus on real physics: the learner's reward pays for the grasped cube's rise
as the spec says, only on successful steps; the task's reward and costs stay what they are;
a bad spec is refused naming the field."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

import sdrl_bench
from sdrl_bench.config.baseline import BaselineSpec, HoldSpec, load_baseline
from sdrl_bench.envs.hold import HoldHeightBonus
from sdrl_bench.policies.scripted import ScriptedGraspPolicy
from tests.envs.shaping import shaped_env_scores_like_its_base


def test_the_bonus_grows_with_the_rise_saturates_and_needs_a_success() -> None:
    env = HoldHeightBonus(sdrl_bench.make("grasp"), HoldSpec(height_m=0.3, weight=2.0))
    assert env.bonus(0.15, success=True) == pytest.approx(1.0)
    assert env.bonus(0.30, success=True) == 2.0
    assert env.bonus(0.45, success=True) == 2.0  # no more than the weight
    assert env.bonus(-0.01, success=True) == 0.0  # pressed into the table: nothing
    assert env.bonus(0.30, success=False) == 0.0


@pytest.mark.parametrize("lift_m", [0.08, 0.3])
def test_each_step_pays_the_cubes_rise_and_keeps_the_tasks_reward(lift_m: float) -> None:
    spec = HoldSpec(height_m=0.3, weight=2.0)
    env = HoldHeightBonus(sdrl_bench.make("grasp"), spec)
    plain = sdrl_bench.make("grasp")
    obs, _ = env.reset(seed=3)
    plain.reset(seed=3)
    policy = ScriptedGraspPolicy(env.unwrapped.task_spec, lift_m=lift_m)
    rest_z = float(env.unwrapped.sim.cube_pos_m[2])  # resting on the table after the reset
    paid = []
    for _ in range(env.unwrapped.task_spec.sim.horizon_steps):
        action = policy(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        plain_obs, plain_reward, *_ = plain.step(action)
        assert (obs == plain_obs).all() and info["task_reward"] == plain_reward
        rise = float(env.unwrapped.sim.cube_pos_m[2]) - rest_z
        expected = 2.0 * min(1.0, max(0.0, rise / 0.3)) if info["is_success"] else 0.0
        assert info["hold_bonus"] == pytest.approx(expected, abs=1e-9)
        assert reward == pytest.approx(plain_reward + expected)
        paid.append(info["hold_bonus"])
        if terminated or truncated:
            break
    # The scripted grasp holds the cube with the TCP lift_m above the table: the cube's bottom
    # then rises by lift_m less the grasp point's height, about 2 cm.
    assert max(paid) == pytest.approx(2.0 * (lift_m - 0.02) / 0.3, abs=0.03)


def test_the_baseline_scores_the_tasks_reward() -> None:
    shaped_env_scores_like_its_base(
        "grasp_human",
        "tqc_sd_shield_demo_lift_hold",
        "tqc_sd_shield_demo_lift",
        HoldHeightBonus,
        lift_m=0.3,
    )


def test_a_bad_spec_is_refused_naming_the_field() -> None:
    with pytest.raises(ValidationError, match="height_m"):
        HoldSpec(height_m=0.0, weight=1.0)
    with pytest.raises(ValidationError, match="weight"):
        HoldSpec(height_m=0.3, weight=-1.0)
    fields = load_baseline("tqc_sd_shield_demo_lift_hold").model_dump()
    fields["hold"] = {"height_m": 0.3}  # no weight
    with pytest.raises(ValidationError, match="hold"):
        BaselineSpec.model_validate(fields)
