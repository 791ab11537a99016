"""Each learner family's training is pinned: a change to what it computes from a seed fails
here until the family's version is bumped (``tests/algos/training_pins.py`` says how)."""

from __future__ import annotations

import pytest

from sdrl_bench.algos.registry import FAMILIES
from tests.algos import training_pins


def test_every_learning_family_is_pinned():
    pins = training_pins.load_pins()
    pinned = {pins[name]["family"] for name in training_pins.PINNED if name in pins}
    assert pinned == {name for name, family in FAMILIES.items() if family.learns}


@pytest.mark.parametrize("baseline", list(training_pins.PINNED))
def test_training_matches_its_pin(baseline):
    pin = training_pins.load_pins()[baseline]
    found = training_pins.fingerprint_in_fresh_process(baseline)
    assert found["version"] == pin["version"], (
        f"{found['family']} is version {found['version']} but its pin is version "
        f"{pin['version']}: pin the new version (python -m tests.algos.training_pins --write)"
    )
    exact = pin["sha256"].get(found["key"])
    if exact is not None:
        # Bit for bit on a host kind with its own pin: stronger than the norms below, which
        # another kind's kernels move by up to 2 %.
        assert found["sha256"] == exact, (
            f"{baseline}: training changed bit for bit on {found['key']} within "
            f"{found['family']} version {found['version']}; bump the version and pin it afresh"
        )
        return
    tolerance = training_pins.SUMMARY_RTOL
    moved = {
        name
        for name, value in found["summary"].items()
        if (pinned := pin["summary"].get(name)) is None
        or abs(value - pinned) > tolerance * abs(pinned)
    }
    assert not moved, (
        f"{baseline}: training's maths changed within {found['family']} version "
        f"{found['version']} (parameter norms moved: {sorted(moved)[:4]}); bump the version"
    )
    pytest.skip(
        f"no bit-exact pin for {found['key']} (parameter norms within {tolerance:.0%}); add one "
        "from an unchanged checkout with python -m tests.algos.training_pins --write"
    )


def test_the_pin_tool_refuses_a_changed_pin_within_a_version():
    base = {"family": "tqc", "version": 1, "key": "k", "summary": {}, "training_cost": {}}
    pins = training_pins.merge({}, "tqc", {**base, "sha256": "a"})
    assert training_pins.merge(pins, "tqc", {**base, "key": "k2", "sha256": "b"})["tqc"][
        "sha256"
    ] == {"k": "a", "k2": "b"}
    with pytest.raises(SystemExit, match="bump the family's version"):
        training_pins.merge(pins, "tqc", {**base, "sha256": "b"})
    bumped = training_pins.merge(pins, "tqc", {**base, "version": 2, "sha256": "b"})
    assert bumped["tqc"]["sha256"] == {"k": "b"}
