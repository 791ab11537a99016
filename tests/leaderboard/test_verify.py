"""``sdrl-bench verify``: re-running a submission's final evaluation reproduces its records,
and a tampered record is caught. Real physics, committed official entries, an exported policy."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from sdrl_bench.cli import main
from sdrl_bench.config.paths import repo_root
from sdrl_bench.envs.tasks.registry import all_specs
from sdrl_bench.leaderboard import render, submit
from sdrl_bench.leaderboard.records import SUFFIX, record_path, record_status
from sdrl_bench.leaderboard.render import board_frame, current_official_files, submission_files
from sdrl_bench.leaderboard.verify import verify
from sdrl_bench.results.files import NOT_RESULTS_SUFFIXES

EPISODES = 4  # of the entry's 100: enough to compare, quick in CI


CURRENT_IDS = {
    "grasp": "sdrl/UR5eGrasp-v2",
    "grasp_obstacle": "sdrl/UR5eGraspObstacle-v2",
    "grasp_human": "sdrl/UR5eGraspHuman-v3",
}


def _committed(algo: str, task: str = "grasp") -> list[Path]:
    """The committed official entries of ``algo`` on the current version of ``task``, as the
    ranked table shows them (none behind a since-bumped shield)."""
    root = repo_root()
    if root is None:
        pytest.skip("not a source checkout")
    folder = root / "leaderboard/submissions/official" / task / algo
    return [
        p
        for p in current_official_files(root / "leaderboard")
        if p.parent == folder and json.loads(p.read_text())["run"]["task_id"] == CURRENT_IDS[task]
    ]


def _official(algo: str, tmp_path: Path, task: str = "grasp") -> Path:
    source = _committed(algo, task)[0]
    data = json.loads(source.read_text())
    final = data["final_evaluation"]
    final["episodes"], final["seeds"] = final["episodes"][:EPISODES], final["seeds"][:EPISODES]
    path = tmp_path / f"{algo}.json"
    path.write_text(json.dumps(data))
    return path


@pytest.mark.parametrize("algo", ["scripted", "random"])
def test_committed_official_entries_reproduce_bit_for_bit(tmp_path, algo, capsys):
    path = _official(algo, tmp_path)
    report = verify(path)
    assert report.ok, report.mismatches
    assert report.identical == EPISODES
    assert main(["verify", str(path)]) == 0
    assert f"{EPISODES} bit for bit" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("task", "algo"), [("grasp_obstacle", "scripted"), ("grasp_human", "scripted_ssm")]
)
def test_recorded_official_entries_are_verified_and_re_run(tmp_path, task, algo):
    """The board's verified marks are checked, not trusted: every current official entry has a
    record that matches its file, and a sample of each task's episodes re-runs bit for bit."""
    root = repo_root()
    assert root is not None
    current = {spec.id for spec in all_specs().values()}
    official = root / "leaderboard/submissions/official"
    entries = [
        p
        for p in submission_files(root / "leaderboard")
        if official in p.parents and json.loads(p.read_text())["run"]["task_id"] in current
    ]
    assert len(entries) >= 21
    for entry in entries:
        assert record_status(entry) is None, entry
    report = verify(_official(algo, tmp_path, task))
    assert report.ok and report.identical == EPISODES, report.mismatches


def test_a_tampered_record_is_rejected(tmp_path):
    path = _official("random", tmp_path)
    data = json.loads(path.read_text())
    data["final_evaluation"]["episodes"][1]["costs"]["collision"] = 0
    data["final_evaluation"]["episodes"][1]["costs"]["speed"] += 1
    path.write_text(json.dumps(data))
    report = verify(path)
    assert not report.ok
    assert any("episode 1" in m and "costs" in m for m in report.mismatches)
    with pytest.raises(SystemExit) as exit_:
        main(["verify", str(path)])
    assert exit_.value.code == 1


def test_a_record_marks_the_entry_verified_until_its_file_changes(tmp_path, capsys):
    path = _official("scripted", tmp_path)
    assert record_status(path) == "no verification record"
    assert main(["verify", str(path), "--record"]) == 0
    assert record_status(path) is None
    board = tmp_path / "board"
    entry = board / "submissions/official/grasp/scripted/me__seed0__x.json"
    entry.parent.mkdir(parents=True)
    shutil.copy(path, entry)
    shutil.copy(record_path(path), record_path(entry))
    assert submission_files(board) == [entry]  # the record is not a results file
    assert board_frame(board).verified.tolist() == [1]
    assert "| 1/1 |" in render(board, "markdown")
    data = json.loads(entry.read_text())
    data["final_evaluation"]["episodes"][0]["return"] += 1.0
    entry.write_text(json.dumps(data))
    assert "other contents" in str(record_status(entry))
    assert board_frame(board).verified.tolist() == [0]


def test_a_failed_verification_writes_no_record(tmp_path):
    path = _official("random", tmp_path)
    data = json.loads(path.read_text())
    data["final_evaluation"]["episodes"][0]["length"] += 1
    path.write_text(json.dumps(data))
    with pytest.raises(SystemExit):
        main(["verify", str(path), "--record"])
    assert not record_path(path).exists()
    assert SUFFIX in NOT_RESULTS_SUFFIXES


def test_a_learned_entry_verifies_from_its_exported_policy(tmp_path):
    pytest.importorskip("onnxruntime", reason="the onnx extra is not installed")
    from sdrl_bench.run.evaluate_saved import evaluate_saved
    from sdrl_bench.run.export import export_policy
    from sdrl_bench.run.runner import run
    from tests.run.test_runner import request

    folder = run(request("tqc", steps=300), tmp_path / "tqc").parent
    policy, _ = export_policy(folder, tmp_path / "entry.onnx")
    results = evaluate_saved(policy, episodes=3, out=tmp_path / "entry.json")
    report = verify(results)  # finds entry.onnx beside entry.json
    assert report.ok and report.identical == 3, report.mismatches
    data = json.loads(results.read_text())
    data["final_evaluation"]["episodes"][0]["return"] += 1.0
    results.write_text(json.dumps(data))
    assert any("return" in m for m in verify(results).mismatches)
    alone = tmp_path / "alone"
    alone.mkdir()
    shutil.copy(results, alone / "entry.json")
    with pytest.raises(FileNotFoundError, match="needs its exported ONNX file"):
        verify(alone / "entry.json")
    # Submitted, the entry carries its policy; verified on the board, it is marked.
    data["final_evaluation"]["episodes"][0]["return"] -= 1.0
    results.write_text(json.dumps(data))
    board = tmp_path / "board"
    (verdict,) = submit(results, board, "me")
    entry = board / verdict.destination
    assert entry.with_suffix(".onnx").is_file()
    assert (entry.parent / (entry.stem + ".onnx.json")).is_file()
    assert submission_files(board) == [entry]
    assert main(["verify", str(entry), "--record"]) == 0
    assert board_frame(board).verified.tolist() == [1]
    policy = entry.with_suffix(".onnx")
    policy.write_bytes(policy.read_bytes() + b"\0")
    assert "policy" in str(record_status(entry))
