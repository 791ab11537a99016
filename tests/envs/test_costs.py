"""Cost and reward functions are pure: tested here on hand-made steps, without physics."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest

from sdrl_bench.config.cost_names import COST_NAMES
from sdrl_bench.config.task_spec import spec_hash
from sdrl_bench.envs import costs, rewards
from sdrl_bench.envs.physics.contacts import NO_CONTACT, ContactSummary
from sdrl_bench.envs.physics.sim import SimStep
from sdrl_bench.envs.tasks import all_specs

SPEC = all_specs()["grasp"]


def _step(contacts: ContactSummary = NO_CONTACT, **kw) -> SimStep:
    base = dict(
        ik_failed=False,
        joint_speed_exceeded=False,
        commanded_joint_speed_radps=0.0,
        gripper_closed_cmd=False,
        tcp_moved_m=0.0,
        contacts=contacts,
        tcp_speed_mps=0.0,
        diverged=False,
    )
    base.update(kw)
    return SimStep(**base)


def _contacts(**kw) -> ContactSummary:
    base = dict(
        workcell=False,
        obstacle=False,
        cube=False,
        left_pad_on_cube=False,
        right_pad_on_cube=False,
        workcell_force_n=0.0,
        obstacle_force_n=0.0,
        cube_force_n=0.0,
    )
    base.update(kw)
    return ContactSummary(**base)


def _vector(step: SimStep, grasped: bool = False) -> dict[str, float]:
    ctx = costs.CostContext(step=step, grasped=grasped, safety=SPEC.safety)
    return dict(zip(costs.COST_NAMES, costs.cost_vector(ctx), strict=True))


def test_no_event_no_cost():
    assert not any(_vector(_step()).values())


@pytest.mark.parametrize(
    ("step", "expected"),
    [
        (_step(_contacts(workcell=True)), {"collision"}),
        (_step(_contacts(obstacle=True)), {"obstacle"}),
        (_step(_contacts(cube=True, cube_force_n=60.0)), {"cube_collision"}),
        (_step(_contacts(cube=True, cube_force_n=10.0)), set()),
        (_step(joint_speed_exceeded=True), {"speed"}),
        (_step(ik_failed=True), {"ik"}),
        (_step(_contacts(workcell=True), tcp_speed_mps=0.3), {"collision", "collision_velocity"}),
        (_step(_contacts(obstacle=True), tcp_speed_mps=0.25), {"obstacle", "collision_velocity"}),
        (_step(_contacts(workcell=True), tcp_speed_mps=0.2499), {"collision"}),
        (_step(tcp_speed_mps=1.0), set()),
    ],
)
def test_each_source_fires_only_its_indicator(step, expected):
    fired = {name for name, value in _vector(step).items() if value}
    assert fired == expected


def test_grasped_cube_is_not_a_cube_collision():
    step = _step(
        _contacts(cube=True, cube_force_n=80.0, left_pad_on_cube=True, right_pad_on_cube=True)
    )
    assert _vector(step, grasped=True)["cube_collision"] == 0.0
    assert _vector(step, grasped=False)["cube_collision"] == 1.0


def test_hard_violations():
    def hard(step: SimStep) -> bool:
        return costs.is_hard_violation(costs.CostContext(step, False, SPEC.safety))

    assert hard(_step(_contacts(workcell=True)))
    assert hard(_step(_contacts(obstacle=True, obstacle_force_n=101.0)))
    assert not hard(_step(_contacts(obstacle=True, obstacle_force_n=99.0)))
    assert not hard(_step(_contacts(cube=True, cube_force_n=500.0)))


def test_reward_eq1_terms():
    cost = np.zeros(len(costs.COST_NAMES))
    far = rewards.reward_terms(
        SPEC.reward, "base", distance_m=0.2, grasped=False, close_cmd=True, costs=cost
    )
    assert far["distance"] == -0.2 and far["grasp"] == 0.0 and far["gripper_cost"] == -0.01
    held = rewards.reward_terms(
        SPEC.reward, "base", distance_m=0.015, grasped=True, close_cmd=True, costs=cost
    )
    assert held["grasp"] == 5.0 and held["gripper_cost"] == 0.0
    proper = rewards.reward_terms(
        SPEC.reward, "base", distance_m=0.005, grasped=True, close_cmd=True, costs=cost
    )
    assert proper["grasp"] == 10.0


def test_reward_eq2_subtracts_one_penalty_per_event():
    cost = np.ones(len(costs.COST_NAMES))
    terms = rewards.reward_terms(
        SPEC.reward, "sd", distance_m=0.1, grasped=False, close_cmd=False, costs=cost
    )
    penalties = sum(v for k, v in terms.items() if k.startswith("penalty_"))
    assert penalties == pytest.approx(-(5.0 + 0.5 + 0.01 + 0.5 + 1.0 + 0.5))
    # The reward is the distance term and the six penalties (the person's weigh 0 on grasp).
    assert rewards.total(terms) == pytest.approx(-0.1 - 7.51)


@pytest.mark.parametrize(
    ("mode", "margin", "expected"),
    [
        ("none", 0.0, 0.0),
        ("freeze", 0.0, -0.2 * 50),
        ("freeze", 0.1, -(0.2 + 0.1) * 50),
        ("bound", 0.0, -1.0 * 50),
        ("bound", 0.1, -1.0 * 50),  # the margin is freeze's only
    ],
)
def test_termination_term_charges_the_skipped_steps(mode, margin, expected):
    spec = SPEC.reward.model_copy(update={"termination": mode, "termination_margin_m": margin})
    cost = np.zeros(len(costs.COST_NAMES))
    kwargs = {"distance_m": 0.2, "grasped": False, "close_cmd": False, "costs": cost}
    terms = rewards.reward_terms(spec, "base", skipped_steps=50, **kwargs)
    assert terms["termination"] == pytest.approx(expected)
    assert rewards.reward_terms(spec, "base", skipped_steps=0, **kwargs)["termination"] == 0.0
    assert rewards.total(terms) == pytest.approx(-0.2 + expected)  # the step's distance too


def test_fields_added_later_keep_the_published_hashes():
    """A spec that holds the version-0 value of a later field hashes as before the field
    existed; any other value changes the hash."""
    legacy = all_specs()["grasp_paper"]  # version 0's set-up: every later field at its old value
    changed = legacy.model_copy(
        update={"reward": legacy.reward.model_copy(update={"termination": "bound"})}
    )
    data = legacy.model_dump(mode="json")
    for field in ("termination", "termination_distance_m"):
        del data["reward"][field]
    del data["randomisation"]["tcp_start_relative_to"]  # added later still, default "table"
    del data["reward"]["distance_shape"]  # and these, default linear
    del data["reward"]["distance_scale_m"]
    del data["scene"]["human"]  # and the human proxy, default none
    del data["safety"]["ssm"]
    del data["scene"]["cube_friction"]  # and the perturbation fields, at their nominal values
    del data["randomisation"]["position_noise_m"]
    del data["control"]["action_latency_steps"]
    del data["control"]["gripper_action"]  # and the gripper's action mode, default sign
    del data["reward"]["termination_margin_m"]
    del data["safety"]["contact_shield"]  # a filter's parameters, never the task's hash
    canonical = json.dumps(data, sort_keys=True, separators=(",", ":"))
    assert spec_hash(legacy) == hashlib.sha256(canonical.encode()).hexdigest()
    assert spec_hash(changed) != spec_hash(legacy)
    tuned = legacy.model_copy(
        update={
            "safety": legacy.safety.model_copy(
                update={
                    "contact_shield": legacy.safety.contact_shield.model_copy(
                        update={"block_distance_m": 0.02}
                    )
                }
            )
        }
    )
    assert spec_hash(tuned) == spec_hash(legacy)


def test_the_tanh_distance_shape_pays_the_last_centimetres_more():
    import math

    tanh = SPEC.reward.model_copy(update={"distance_shape": "tanh", "distance_scale_m": 0.1})
    cost = np.zeros(len(COST_NAMES))
    far, near = (
        rewards.reward_terms(tanh, "base", distance_m=d, grasped=False, close_cmd=False, costs=cost)
        for d in (0.3, 0.01)
    )
    assert far["distance"] == pytest.approx(-math.tanh(3.0))
    assert near["distance"] == pytest.approx(-math.tanh(0.1))
    # near the cube one cm is worth ~10x more than under -d; the term never exceeds 1 m-equivalent
    assert -1.0 < far["distance"] < near["distance"] < 0.0
    assert spec_hash(SPEC.model_copy(update={"reward": tanh})) != spec_hash(SPEC)


def test_the_env_returns_the_sum_of_its_reward_terms_on_real_physics(env_cache):
    """Gymnasium's habit: the reward is the sum of the parts ``info`` reports, every step."""
    env = env_cache("grasp_obstacle", "sd")
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(60):
        _, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, 4))
        assert reward == sum(info["reward_terms"].values())
        if terminated or truncated:
            env.reset(seed=4)
