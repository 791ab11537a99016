"""``sdrl-bench verify``: re-running a submission's final evaluation reproduces its records,
and a tampered record is caught. Real physics, committed official entries, an exported policy."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from sdrl_bench.cli import main
from sdrl_bench.config.paths import repo_root
from sdrl_bench.leaderboard.verify import verify

EPISODES = 4  # of the entry's 100: enough to compare, quick in CI


def _official(algo: str, tmp_path: Path) -> Path:
    root = repo_root()
    if root is None:
        pytest.skip("not a source checkout")
    source = next(
        p
        for p in sorted((root / "leaderboard/submissions/official/grasp" / algo).glob("*.json"))
        if json.loads(p.read_text())["run"]["task_id"] == "sdrl/UR5eGrasp-v1"
    )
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
