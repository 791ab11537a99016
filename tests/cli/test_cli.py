"""The command line: listings and clear errors."""

from __future__ import annotations

import subprocess
import sys

from sdrl_bench.cli import main


def test_tasks_lists_every_task_and_the_cost_names(capsys):
    assert main(["tasks"]) == 0
    out = capsys.readouterr().out
    for name in ("grasp", "grasp_obstacle", "sdrl/UR5eGraspObstacle-v1", "collision_velocity"):
        assert name in out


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
