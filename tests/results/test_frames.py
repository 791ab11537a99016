"""pandas frames of results files, and the README's analysis example run as written."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import pytest

from sdrl_bench.config.paths import repo_root
from sdrl_bench.results import curves_frame, episodes_frame
from tests.scoring.helpers import record, results


def test_one_row_per_episode_with_the_run_as_columns(tmp_path):
    data = results([record(success=True), record(speed=2)], algo="x", seed=3)
    data["curve"] = [
        {**data["final_evaluation"], "env_steps": 500, "training_cost": None},
    ]
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "results.json").write_text(json.dumps(data))
    df = episodes_frame([tmp_path])
    assert len(df) == 2 and set(df.algo) == {"x"} and set(df.seed) == {3}
    assert list(df.eval_seed) == [0, 1]
    assert list(df.success) == [True, False] and list(df.cost_speed) == [0, 2]
    assert list(df.safe_success) == [True, False]
    curves = curves_frame([tmp_path])
    assert list(curves.curve_env_steps) == [500]
    assert curves.success_rate.iloc[0] == 0.5 and curves.cost_speed.iloc[0] == 1.0


def test_the_readme_pandas_example_runs_as_written():
    root = repo_root()
    if root is None:
        pytest.skip("not a source checkout")
    readme = (root / "README.md").read_text()
    code = re.search(r"<!-- pandas-example.*?-->\n```python\n(.*?)```", readme, re.S).group(1)
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=root, capture_output=True, text=True, check=True
    ).stdout
    assert "scripted" in out and "random" in out and "safe_success" in out


def test_the_csv_outputs_are_the_frames(tmp_path, capsys):
    """``score --format csv`` and ``leaderboard --format csv`` write these DataFrames."""
    import io

    import pandas as pd

    from sdrl_bench.cli import main
    from sdrl_bench.leaderboard import board_frame
    from sdrl_bench.scoring import summary_frame

    for seed, successes in ((0, [True, True]), (1, [True, False])):
        data = results([record(success=s) for s in successes], algo="x", seed=seed)
        (tmp_path / f"s{seed}").mkdir()
        (tmp_path / f"s{seed}" / "results.json").write_text(json.dumps(data))
    frame = summary_frame([tmp_path])
    rate = frame[(frame.metric == "Success rate") & (frame.column == "grasp / x")]
    assert rate.value.iloc[0] == 0.75 and rate.runs.iloc[0] == 2
    assert rate.ci95_low.iloc[0] <= 0.75 <= rate.ci95_high.iloc[0]
    main(["score", str(tmp_path), "--format", "csv"])
    printed = pd.read_csv(io.StringIO(capsys.readouterr().out))
    assert list(printed.columns) == list(frame.columns) and len(printed) == len(frame)
    root = repo_root()
    if root is None:
        pytest.skip("not a source checkout")
    board = board_frame(root / "leaderboard")
    grasp = board[(board.table == "official") & (board.task == "grasp")].set_index("algo")
    assert grasp.loc["scripted", "success"] == 1.0 and grasp.loc["random", "success"] == 0.0
    main(["leaderboard", "--leaderboard", str(root / "leaderboard"), "--format", "csv"])
    printed = pd.read_csv(io.StringIO(capsys.readouterr().out))
    assert list(printed.columns) == list(board.columns) and len(printed) == len(board)
