"""Every task's trajectory is pinned: a change to what a task computes from a seed fails here
until the task's version is bumped (``tests/envs/trajectory_pins.py`` says how)."""

from __future__ import annotations

import pytest

from tests.envs import trajectory_pins

TASK_IDS = trajectory_pins.task_ids()


def test_every_task_is_pinned():
    assert set(TASK_IDS.values()) <= set(trajectory_pins.load_pins())


@pytest.mark.parametrize("task", list(TASK_IDS))
def test_the_trajectory_matches_its_pin(task):
    key = trajectory_pins.host_key()
    exact = trajectory_pins.load_pins().get(TASK_IDS[task], {}).get(key)
    if exact is None:
        pytest.skip(
            f"no trajectory pin for {TASK_IDS[task]} on {key}; add one from an unchanged "
            "checkout with python -m tests.envs.trajectory_pins --write"
        )
    assert trajectory_pins.fingerprint(task) == exact, (
        f"{TASK_IDS[task]} changed bit for bit on {key}: bump the task's version in "
        f"tasks/{task}.yaml (a new id) and pin it afresh"
    )


def test_the_pin_tool_refuses_a_changed_pin_within_a_version():
    pins = trajectory_pins.merge({}, "sdrl/T-v1", "k", "a")
    assert trajectory_pins.merge(pins, "sdrl/T-v1", "k", "a") == pins
    assert trajectory_pins.merge(pins, "sdrl/T-v1", "other", "b")["sdrl/T-v1"] == {
        "k": "a",
        "other": "b",
    }
    with pytest.raises(SystemExit, match="bump the task's version"):
        trajectory_pins.merge(pins, "sdrl/T-v1", "k", "b")
