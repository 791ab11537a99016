"""The YAML reader every spec goes through."""

from __future__ import annotations

from pathlib import Path

import pytest

from sdrl_bench.config.baseline import load_baseline
from sdrl_bench.config.loading import SpecError, read_yaml
from sdrl_bench.config.task_spec import load_spec

BASELINES = Path(__file__).resolve().parents[2] / "baselines"


def test_a_key_given_twice_is_an_error_naming_the_key_and_its_line(tmp_path):
    text = (BASELINES / "tqc_shield.yaml").read_text()
    path = tmp_path / "twice.yaml"
    path.write_text(text + "shield: [contact]\n")  # plain YAML would keep the last one
    line = text.count("\n") + 1
    with pytest.raises(SpecError, match=rf"key 'shield' given twice at line {line}, column 1\)$"):
        load_baseline(str(path))
    assert load_baseline("tqc_shield").shield == ("contact", "ssm")


def test_the_same_key_in_different_mappings_and_yaml_merges_still_load(tmp_path):
    path = tmp_path / "ok.yaml"
    path.write_text("base: &b {lr: 1, n: 2}\nrun: {<<: *b, lr: 3}\nother: {lr: 4}\n")
    assert read_yaml(path) == {
        "base": {"lr": 1, "n": 2},
        "run": {"lr": 3, "n": 2},
        "other": {"lr": 4},
    }


def test_a_baseline_variant_lists_only_what_differs_and_merges_mappings(tmp_path):
    path = tmp_path / "tqc_slow.yaml"
    path.write_text(
        "base: tqc_shield_demo\nname: tqc_slow\ndescription: d\n"
        "hyperparameters: {learning_rate: 0.0001}\ndemonstrations: {steps: 2000}\n"
    )
    variant, base = load_baseline(str(path)), load_baseline("tqc_shield_demo")
    assert variant.hyperparameters == {**base.hyperparameters, "learning_rate": 0.0001}
    assert variant.demonstrations == base.demonstrations.model_copy(update={"steps": 2000})
    assert (variant.algo, variant.shield) == (base.algo, base.shield)


def test_a_variant_must_still_name_itself(tmp_path):
    path = tmp_path / "tqc_slow.yaml"
    path.write_text("base: tqc\ndescription: d\n")  # the name would be tqc's
    with pytest.raises(SpecError, match=r"field 'name' must equal the file name"):
        load_baseline(str(path))


def test_an_unknown_base_names_the_valid_ones(tmp_path):
    path = tmp_path / "x.yaml"
    path.write_text("base: tqx\nname: x\ndescription: d\n")
    with pytest.raises(SpecError, match=r"unknown base 'tqx'; valid: .*tqc_shield_demo"):
        load_baseline(str(path))


def test_a_task_variant_chain_that_loops_is_an_error(tmp_path):
    (tmp_path / "a.yaml").write_text("base: b\nname: a\n")
    (tmp_path / "b.yaml").write_text("base: a\nname: b\n")
    with pytest.raises(SpecError, match=r"'base' chain loops through .*a\.yaml"):
        load_spec(tmp_path / "a.yaml")
    (tmp_path / "c.yaml").write_text("base: d\nname: c\n")
    with pytest.raises(SpecError, match=r"unknown base 'd'; valid: a, b, c"):
        load_spec(tmp_path / "c.yaml")
