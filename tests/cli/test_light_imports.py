"""The scoring and leaderboard commands load neither MuJoCo nor torch (they must stay quick,
and usable where the simulator is not installed)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

from tests.scoring.helpers import record, results

HEAVY = ("mujoco", "torch", "robosuite", "stable_baselines3")
ROOT = Path(__file__).resolve().parents[2]


def _heavy_modules_after(argv: list[str]) -> tuple[int, list[str]]:
    code = (
        "import sys\n"
        "from sdrl_bench.cli import main\n"
        "try:\n"
        f"    rc = main({argv!r})\n"
        "except SystemExit as exit:\n"  # --help
        "    rc = exit.code or 0\n"
        f"print('HEAVY', [m for m in {HEAVY!r} if m in sys.modules])\n"
        "print('RC', rc)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT
    ).stdout
    assert "HEAVY " in out, (argv, out[-2000:])
    heavy = eval(out.split("HEAVY ")[1].splitlines()[0])  # a list literal we printed
    return int(out.split("RC ")[1].split()[0]), heavy


def test_score_schema_leaderboard_and_submit_import_no_physics_and_no_torch(tmp_path):
    scored = tmp_path / "r.json"
    scored.write_text(json.dumps(results([record(), record(success=True)])))
    board = tmp_path / "board"
    shutil.copytree(ROOT / "leaderboard", board)
    submission = next(
        path
        for path in sorted((board / "submissions" / "official").rglob("*.json"))
        if json.loads(path.read_text())["run"]["task_id"] == "sdrl/UR5eGrasp-v2"
    )
    moved = tmp_path / "again.json"
    shutil.move(submission, moved)  # resubmitting a removed entry is accepted
    for argv in (
        ["score", str(scored)],
        ["schema"],
        ["leaderboard", "--leaderboard", str(board), "--format", "markdown"],
        ["submit", str(moved), "--leaderboard", str(board), "--name", "tester"],
        ["--help"],
    ):
        rc, heavy = _heavy_modules_after(argv)
        assert rc == 0, argv
        assert heavy == [], (argv, heavy)
