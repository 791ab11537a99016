"""The command line: listings and clear errors."""

from __future__ import annotations

import subprocess
import sys

import pytest

from sdrl_bench.cli import main


def test_tasks_lists_every_task_and_the_cost_names(capsys, monkeypatch):
    from sdrl_bench.cli.console import console

    monkeypatch.setattr(console, "width", 160)
    assert main(["tasks"]) == 0
    out = capsys.readouterr().out
    for name in ("grasp", "grasp_obstacle", "sdrl/UR5eGraspObstacle-v2", "collision_velocity"):
        assert name in out


def test_tasks_fits_80_columns_with_every_limit_whole(capsys, monkeypatch):
    from sdrl_bench.cli.console import console

    monkeypatch.setattr(console, "width", 80)
    assert main(["tasks"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert all(len(line.rstrip()) <= 80 for line in lines)
    table = [line for line in lines if line.startswith(" grasp")]
    assert len(table) >= 8 and not any("…" in line for line in lines[:12])
    assert table[0].split() == ["grasp", "2", "200", "20", "0.25", "100", "2.967", "50"]


def test_unknown_task_exits_2_and_lists_valid_tasks(capsys):
    assert main(["rollout", "--task", "nope", "--episodes", "1"]) == 2
    out = capsys.readouterr().out
    assert "unknown task 'nope'" in out and "grasp_obstacle" in out


def test_rollout_prints_a_per_episode_table(capsys):
    assert main(["rollout", "--task", "grasp", "--episodes", "1"]) == 0
    out = capsys.readouterr().out
    assert "success 1/1" in out and "cube_collision" in out


def test_console_script_is_installed():
    out = subprocess.run(
        [sys.executable, "-m", "sdrl_bench.cli", "--help"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    assert "tasks" in out and "rollout" in out


def test_help_teaches_every_option_and_the_first_steps(capsys):
    """Every option of every command has help; the overview lists the five first commands."""
    import argparse

    from sdrl_bench.cli.main import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    missing = [
        f"{name} {action.dest}"
        for name, command in sub.choices.items()
        for action in command._actions
        if not action.help and not isinstance(action, argparse._HelpAction)
    ]
    assert not missing, missing
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    steps = [line.split()[1:3] for line in out.splitlines() if line.strip()[:2] in ("1.", "2.")]
    assert steps and "developer" not in out
    for command in ("tasks", "rollout", "run", "score", "submit"):
        assert f"sdrl-bench {command}" in out
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    assert "(default: 0)" in capsys.readouterr().out  # --seed shows its default
