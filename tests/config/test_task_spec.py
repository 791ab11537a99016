"""Task specs are strict: every error names the file and the field."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from sdrl_bench.config.task_spec import SpecError, load_spec, with_overrides
from sdrl_bench.envs.tasks.registry import all_specs, specs_dir


@pytest.fixture()
def grasp_data() -> dict:
    return yaml.safe_load((specs_dir() / "grasp.yaml").read_text())


def _write(tmp_path: Path, data: dict, name: str = "grasp.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


def test_unknown_key_names_file_and_field(tmp_path, grasp_data):
    grasp_data["safety"]["force_limt_n"] = 1.0
    path = _write(tmp_path, grasp_data)
    with pytest.raises(SpecError, match=r"(?s)grasp\.yaml.*safety\.force_limt_n.*Extra inputs"):
        load_spec(path)


def test_missing_key_names_the_field(tmp_path, grasp_data):
    del grasp_data["sim"]["horizon_steps"]
    with pytest.raises(SpecError, match=r"sim\.horizon_steps.*Field required"):
        load_spec(_write(tmp_path, grasp_data))


def test_wrong_type_names_the_field(tmp_path, grasp_data):
    grasp_data["safety"]["tcp_speed_limit_mps"] = "fast"
    with pytest.raises(SpecError, match=r"safety\.tcp_speed_limit_mps"):
        load_spec(_write(tmp_path, grasp_data))


def test_wrong_vector_length_names_the_field(tmp_path, grasp_data):
    grasp_data["control"]["workspace_low_m"] = [0.0, 0.0]
    with pytest.raises(SpecError, match=r"control\.workspace_low_m"):
        load_spec(_write(tmp_path, grasp_data))


def test_non_whole_substeps_are_rejected(tmp_path, grasp_data):
    grasp_data["sim"]["control_freq_hz"] = 30.0
    with pytest.raises(SpecError, match=r"sim.*whole number"):
        load_spec(_write(tmp_path, grasp_data))


def test_invalid_yaml_is_reported(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("name: [unclosed")
    with pytest.raises(SpecError, match=r"broken\.yaml.*not valid YAML"):
        load_spec(path)


def test_variant_inherits_and_overrides_its_base(tmp_path, grasp_data):
    _write(tmp_path, grasp_data)
    variant = {"base": "grasp", "name": "v", "id": "sdrl/V-v0", "scene": {"table_raise_m": 0.1}}
    spec = load_spec(_write(tmp_path, variant, "v.yaml"))
    assert spec.scene.table_raise_m == 0.1
    assert spec.scene.cube_edge_m == grasp_data["scene"]["cube_edge_m"]


def test_variant_with_a_bad_field_is_still_strict(tmp_path, grasp_data):
    _write(tmp_path, grasp_data)
    variant = {"base": "grasp", "name": "v", "id": "sdrl/V-v0", "scene": {"table_rise_m": 0.1}}
    with pytest.raises(SpecError, match=r"scene\.table_rise_m"):
        load_spec(_write(tmp_path, variant, "v.yaml"))


def test_spec_hash_changes_with_values_not_formatting(tmp_path, grasp_data):
    original = all_specs()["grasp"]
    reformatted = tmp_path / "grasp.yaml"
    reformatted.write_text("# a comment\n" + yaml.safe_dump(grasp_data, default_flow_style=True))
    assert load_spec(reformatted).spec_hash == original.spec_hash
    changed = with_overrides(original, {"safety.force_limit_n": 150.0})
    assert changed.spec_hash != original.spec_hash


def test_override_typo_is_an_error():
    with pytest.raises(SpecError, match=r"unknown task-spec override 'safety\.forse_limit_n'"):
        with_overrides(all_specs()["grasp"], {"safety.forse_limit_n": 1.0})


def test_override_type_is_validated():
    with pytest.raises(SpecError, match=r"safety\.force_limit_n"):
        with_overrides(all_specs()["grasp"], {"safety.force_limit_n": "lots"})


def test_shipped_specs_have_versions_and_unique_ids():
    specs = all_specs()
    assert len({s.id for s in specs.values()}) == len(specs)
    for name, spec in specs.items():
        # The Gymnasium id carries the version (a bump is a new id).
        assert spec.name == name and spec.id.startswith("sdrl/")
        assert spec.id.endswith(f"-v{spec.version}")
