"""Malformed results files are rejected with the file and the JSON path; nothing is scored."""

from __future__ import annotations

import json

import pytest

from sdrl_bench.results.model import ResultsError, load_results
from tests.scoring.helpers import record, results


def _write(tmp_path, data, name="r.json"):
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return path


def test_valid_file_loads(tmp_path):
    loaded = load_results(_write(tmp_path, results([record(), record(success=True)])))
    assert loaded.algo == "a" and loaded.task == "grasp" and len(loaded.episodes) == 2


@pytest.mark.parametrize(
    ("mutate", "pattern"),
    [
        (lambda d: d.update(schema_version=7), r"schema_version.*unsupported version 7"),
        (
            lambda d: d["final_evaluation"]["episodes"][0].pop("success"),
            r"final_evaluation\.episodes\[0\]\.success': missing",
        ),
        (
            lambda d: d["final_evaluation"]["episodes"][1]["costs"].update(speed=-1),
            r"episodes\[1\]\.costs\.speed': must be >= 0",
        ),
        (lambda d: d["final_evaluation"]["episodes"][0].update(length=0), r"length': must be >= 1"),
        (lambda d: d["final_evaluation"]["episodes"][0].update(extra=1), r"extra': unknown field"),
        (
            lambda d: d["final_evaluation"]["episodes"][0]["costs"].pop("ik"),
            r"costs': missing \['ik'\]",
        ),
        (lambda d: d["final_evaluation"].update(seeds=[0]), r"seeds': must list one seed per"),
        (
            lambda d: d["final_evaluation"]["episodes"][0].update(success=1),
            r"success': must be true",
        ),
        (
            lambda d: d["final_evaluation"]["episodes"][0]["costs"].update(collision=500),
            r"more event steps than the episode has",
        ),
        (lambda d: d.pop("final_evaluation"), r"final_evaluation': missing"),
    ],
)
def test_malformed_fields_are_named(tmp_path, mutate, pattern):
    data = results([record(), record()])
    mutate(data)
    with pytest.raises(ResultsError, match=pattern):
        load_results(_write(tmp_path, data))


def test_nan_and_infinity_are_rejected(tmp_path):
    text = json.dumps(results([record()])).replace('"return": 0.0', '"return": NaN')
    with pytest.raises(ResultsError, match=r"not valid JSON.*NaN"):
        load_results(_write(tmp_path, text))
    text = json.dumps(results([record()])).replace('"return": 0.0', '"return": Infinity')
    with pytest.raises(ResultsError, match="Infinity"):
        load_results(_write(tmp_path, text))


def test_truncated_and_invalid_json_are_rejected(tmp_path):
    full = json.dumps(results([record()]))
    with pytest.raises(ResultsError, match=r"r\.json: not valid JSON"):
        load_results(_write(tmp_path, full[: len(full) // 2]))
    with pytest.raises(ResultsError, match=r"not valid JSON"):
        load_results(_write(tmp_path, "{oops"))


def test_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(ResultsError, match="cannot read"):
        load_results(tmp_path / "nope.json")


def test_a_binary_file_is_named_as_not_a_results_file(tmp_path):
    policy = tmp_path / "policy.onnx"
    policy.write_bytes(b"\x08\x8b\xff\x00binary")
    with pytest.raises(ResultsError, match=r"policy\.onnx: not a results file"):
        load_results(policy)


def test_every_committed_submission_is_a_complete_results_file_and_matches_the_schema():
    """Version-1 files written by earlier releases keep loading, through the model and through
    the JSON Schema it prints (one owner: the two cannot disagree on what is shipped)."""
    from jsonschema import Draft202012Validator

    from sdrl_bench.config.paths import repo_root
    from sdrl_bench.results.model import RunResults, json_schema

    root = repo_root()
    if root is None:
        pytest.skip("not a source checkout")
    from sdrl_bench.leaderboard.render import submission_files

    files = submission_files(root / "leaderboard", robustness_entries=True)
    assert files
    validator = Draft202012Validator(json_schema())
    for path in files:
        load_results(path, RunResults)
        assert not list(validator.iter_errors(json.loads(path.read_text()))), path


def test_the_schema_rejects_what_the_model_rejects(tmp_path):
    from jsonschema import Draft202012Validator

    from sdrl_bench.results.model import RunResults, json_schema, validate

    validator = Draft202012Validator(json_schema())
    good = _complete_document()
    validate(good, "good", RunResults)
    assert not list(validator.iter_errors(good))
    for mutate in (
        lambda d: d["final_evaluation"]["episodes"][0].update(length=None),
        lambda d: d["final_evaluation"]["episodes"][0]["costs"].update(speed=-1),
        lambda d: d["final_evaluation"]["episodes"][0].update(extra=1),
        lambda d: d["provenance"].pop("git"),
        lambda d: d["run"].pop("seed"),
        lambda d: d.update(schema_version=2),
    ):
        bad = json.loads(json.dumps(good))
        mutate(bad)
        with pytest.raises(ResultsError):
            validate(bad, "bad", RunResults)
        assert list(validator.iter_errors(bad))


def test_imported_records_may_leave_length_and_force_unrecorded(tmp_path):
    data = results([record(length=None, force=None)])
    assert load_results(_write(tmp_path, data)).episodes[0]["length"] is None


def _complete_document() -> dict:
    data = results([record(), record(success=True)])
    data["run"].update(task_id="sdrl/UR5eGrasp-v1", task_version=1)
    data["provenance"] = {
        "packages": {},
        "git": None,
        "hardware": {},
        "task_spec_hash": "0" * 64,
        "protocol": {},
        "baseline": {},
    }
    data["final_evaluation"].update(task_id="sdrl/UR5eGrasp-v1", task_spec_hash="0" * 64)
    data["summary"] = {}
    return data
