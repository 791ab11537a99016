"""The YAML reader every spec goes through."""

from __future__ import annotations

from pathlib import Path

import pytest

from sdrl_bench.config.baseline import load_baseline
from sdrl_bench.config.loading import SpecError, read_yaml

BASELINES = Path(__file__).resolve().parents[2] / "baselines"


def test_a_key_given_twice_is_an_error_naming_the_key_and_its_line(tmp_path):
    text = (BASELINES / "tqc_shield_demo.yaml").read_text()
    path = tmp_path / "twice.yaml"
    path.write_text(text + "shield: [contact]\n")  # plain YAML would keep the last one
    line = text.count("\n") + 1
    with pytest.raises(SpecError, match=rf"key 'shield' given twice at line {line}, column 1\)$"):
        load_baseline(str(path))
    assert load_baseline("tqc_shield_demo").shield == ("contact", "ssm")


def test_the_same_key_in_different_mappings_and_yaml_merges_still_load(tmp_path):
    path = tmp_path / "ok.yaml"
    path.write_text("base: &b {lr: 1, n: 2}\nrun: {<<: *b, lr: 3}\nother: {lr: 4}\n")
    assert read_yaml(path) == {
        "base": {"lr": 1, "n": 2},
        "run": {"lr": 3, "n": 2},
        "other": {"lr": 4},
    }
