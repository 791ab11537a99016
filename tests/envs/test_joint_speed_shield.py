"""The joint-speed shield on real physics: a full-speed push that the safety layer would refuse
step after step moves behind the shield, within the limit; a step within it passes untouched."""

from __future__ import annotations

import numpy as np
import pytest

import sdrl_bench
from sdrl_bench.envs.factory import baseline_env, shield_record
from sdrl_bench.envs.joint_speed_shield import JointSpeedShield

SPEED = 3  # index of the ``speed`` cost
# From seed 3's start, straight toward the robot and down at full speed: the arm folds, and
# from the fifth step every full step needs about 3 rad/s of a joint (the limit is lower).
FOLDING_PUSH = [-1.0, 0.0, -1.0, 0.0]


def _push(env, action, steps=120):
    env.reset(seed=3)
    start = env.unwrapped.sim.tcp_pos_m.copy()
    events, records = 0, []
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(np.array(action, dtype=np.float32))
        events += int(info["cost"][SPEED])
        records.append((obs, reward, info["joint_speed_radps"]))
        if terminated or truncated:
            break
    moved = float(np.linalg.norm(env.unwrapped.sim.tcp_pos_m - start))
    return events, moved, records


def test_a_push_the_safety_layer_refuses_moves_behind_the_shield_within_the_limit():
    plain_events, plain_moved, _ = _push(sdrl_bench.make("grasp"), FOLDING_PUSH)
    shielded = JointSpeedShield(sdrl_bench.make("grasp"))
    events, moved, records = _push(shielded, FOLDING_PUSH)
    limit = shielded.unwrapped.task_spec.safety.joint_speed_limit_radps
    assert plain_events >= 100  # the probe does exercise the refusal
    assert events == 0
    assert moved > 3 * plain_moved
    assert 0 < shielded.interventions < 20
    assert max(speed for *_, speed in records) <= limit


def test_a_step_within_the_limit_passes_bit_for_bit():
    _, _, plain = _push(sdrl_bench.make("grasp"), [-1.0, 0.0, 0.0, 0.0])
    shielded = JointSpeedShield(sdrl_bench.make("grasp"))
    _, _, behind = _push(shielded, [-1.0, 0.0, 0.0, 0.0])
    assert shielded.interventions == 0
    for (obs_a, reward_a, _), (obs_b, reward_b, _) in zip(plain, behind, strict=True):
        assert obs_a.tobytes() == obs_b.tobytes() and reward_a == reward_b


def test_a_baseline_lists_it_innermost_and_results_record_it():
    fields = {"reward": "base", "shield": ["contact", "joint_speed"]}
    env = baseline_env("grasp", fields)
    assert isinstance(env.env, JointSpeedShield)  # inside the contact shield
    names = [layer["name"] for layer in shield_record(env)["layers"]]
    assert names == ["contact", "joint_speed"]
    assert shield_record(env)["layers"][1]["parameters"] == {"speed_fraction": 0.95}


def test_it_refuses_a_bad_fraction():
    with pytest.raises(ValueError, match="speed_fraction"):
        JointSpeedShield(sdrl_bench.make("grasp"), speed_fraction=1.5)
