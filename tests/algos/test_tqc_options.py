"""Our TQC options are split from sb3-contrib's arguments and checked, naming the field."""

from __future__ import annotations

import pytest

from sdrl_bench.algos.tqc_options import TqcOptions, split


def test_split_takes_out_our_options_and_keeps_sb3_arguments():
    options, rest = split({"n_steps": 5, "critic_layer_norm": True, "tau": 0.005, "gamma": 0.99})
    assert options == TqcOptions(n_steps=5, critic_layer_norm=True)
    assert rest == {"tau": 0.005, "gamma": 0.99}
    assert split({})[0] == TqcOptions()


@pytest.mark.parametrize(
    ("field", "value"),
    [("n_steps", 0), ("n_steps", 2.5), ("reward_scale", -1.0), ("noise_color", -0.5),
     ("critic_layer_norm", "yes"), ("n_steps", True)],
)  # fmt: skip
def test_a_bad_value_names_its_field(field, value):
    with pytest.raises(TypeError, match=field):
        split({field: value})


def test_a_whole_number_is_a_valid_float():
    assert split({"reward_scale": 1})[0].reward_scale == 1.0
