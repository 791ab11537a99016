"""Robustness entries (``submit --robustness``): the rows of ``sdrl-bench robustness`` are
accepted only as what they claim (the current spec under the recorded perturbation, the official
evaluation) and make one table per task on the board. Real, committed robustness results."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from sdrl_bench.cli import main
from sdrl_bench.config.paths import repo_root
from sdrl_bench.leaderboard import SubmissionError, render, submit
from sdrl_bench.leaderboard.render import submission_files

ROWS = ("nominal", "friction2", "latency2", "disturbed")


@pytest.fixture
def rows(tmp_path) -> Path:
    root = repo_root()
    if root is None:
        pytest.skip("not a source checkout")
    folder = tmp_path / "rows"
    folder.mkdir()
    for key in ROWS:
        shutil.copy(root / "results/robustness/scripted_grasp" / f"{key}.json", folder)
    return folder


def test_robustness_rows_make_a_table_and_stay_out_of_the_rankings(tmp_path, rows, capsys):
    board = tmp_path / "board"
    argv = ["submit", str(rows), "--robustness", "--leaderboard", str(board)]
    assert main([*argv, "--new-board"]) == 0
    assert "robustness (latency2)" in capsys.readouterr().out
    assert submission_files(board) == []  # not ranked entries
    md = render(board, "markdown")
    assert "## grasp — robustness" in md
    header = next(line for line in md.splitlines() if line.startswith("| algo | submitter"))
    assert header.split(" | ")[3:] == [
        "nominal",
        "friction x2",
        "latency +2 steps",
        "disturbance variant |",
    ]
    # latency +2: success 0.76, safe success 0.30 (results/robustness/README.md)
    assert "| scripted | " in md and "| 1 | 1.00 / 1.00 | 1.00 / 1.00 | 0.76 / 0.30 |" in md
    assert 'id="robustness-grasp"' in render(board, "html")
    with pytest.raises(SubmissionError, match="duplicate"):
        submit(rows / "friction2.json", board, "me", robustness_entries=True)


def test_a_row_must_be_run_under_the_perturbation_it_claims(tmp_path, rows):
    path = rows / "friction2.json"
    data = json.loads(path.read_text())
    data["run"]["perturbation"] = {"friction": 0.5}
    path.write_text(json.dumps(data))
    with pytest.raises(SubmissionError, match=r"task_spec_hash.*friction"):
        submit(path, tmp_path / "board", "me", robustness_entries=True)
    data["run"]["perturbation"] = {"gravity": 2.0}
    path.write_text(json.dumps(data))
    with pytest.raises(SubmissionError, match=r"run\.perturbation"):
        submit(path, tmp_path / "board", "me", robustness_entries=True)
    assert not (tmp_path / "board").exists()


def test_a_perturbed_row_is_not_a_ranked_entry(tmp_path, rows):
    with pytest.raises(SubmissionError, match="the task was modified"):
        submit(rows / "friction2.json", tmp_path / "board", "me")
