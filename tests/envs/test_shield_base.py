"""Every shield is registered once, by one name, and records and checkpoints itself the same way."""

from __future__ import annotations

import importlib

import numpy as np
import pytest

from sdrl_bench.config.baseline import SHIELD_VERSIONS
from sdrl_bench.envs.factory import SHIELDS, baseline_env, shield_record
from sdrl_bench.envs.shield_base import Shield, largest_fraction


def test_each_versioned_shield_is_built_by_the_factory_under_its_own_name():
    assert sorted(name for name, _, _ in SHIELDS) == sorted(SHIELD_VERSIONS)
    for name, module, cls in SHIELDS:
        shield = getattr(importlib.import_module(module), cls)
        assert issubclass(shield, Shield) and name == shield.NAME
        assert SHIELD_VERSIONS[name] == importlib.import_module(module).VERSION


def test_a_shielded_env_records_each_layer_outside_in_and_restores_its_counters():
    env = baseline_env(
        "grasp_human", {"reward": "base", "shield": ["contact", "ssm", "joint_speed"]}
    )
    record = shield_record(env)
    assert [layer["name"] for layer in record["layers"]] == ["contact", "ssm", "joint_speed"]
    assert record["layers"][0]["parameters"] == env.params.model_dump()
    env.reset(seed=3)
    for _ in range(20):  # full speed down onto the table: the contact shield brakes
        env.step(np.array([0.0, 0.0, -1.0, 0.0]))
    state = env.get_state()
    assert state["interventions"] > 0
    env.reset(seed=4)
    assert env.interventions == 0
    env.set_state(state)
    assert env.get_state() == state


@pytest.mark.parametrize("edge", [0.0, 0.3, 0.7, 0.999])
def test_the_bisection_finds_the_largest_fraction_to_its_resolution(edge):
    found = largest_fraction(lambda k: k <= edge, 12)
    assert found <= edge < found + 2**-12
