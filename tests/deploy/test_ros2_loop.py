"""Closed loop over real ROS 2 middleware: ``sdrl-bench serve`` and ``sdrl-bench sim-robot`` as
two processes talking DDS on the loopback, on a domain of their own.

Needs the ``[ros]`` extra (CI installs it); skipped with the reason otherwise.
"""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sdrl_bench.envs.factory import baseline_env
from sdrl_bench.policies.scripted import ScriptedGraspPolicy
from sdrl_bench.run.evaluation import run_episode
from tests.deploy.test_controller import LEARNED, _events

pytest.importorskip("rclpy", reason="ROS 2 is not installed: pip install 'sdrl-bench[ros]'")

CLI = [sys.executable, "-m", "sdrl_bench.cli.main"]
IDLE = {"no joint state received yet", "no fresh joint state within 0.100 s"}
"""The watchdog's holds while no robot publishes: before the first and after the last episode."""


def _ros_env() -> dict[str, str]:
    """The loopback only, and a DDS domain no other test (or machine) shares."""
    env = dict(os.environ)
    env.pop("ROS_LOCALHOST_ONLY", None)
    env.pop("ROS_STATIC_PEERS", None)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["ROS_DOMAIN_ID"] = str(random.Random().randrange(100, 200))
    return env


def closed_loop(
    tmp_path: Path, serve: list[str], sim: list[str], timeout_s: float = 240.0
) -> tuple[dict, dict]:
    """Run the two processes to the end of sim-robot's episodes; their JSON outputs."""
    env = _ros_env()
    stats, out = tmp_path / "serve.json", tmp_path / "sim.json"
    server = subprocess.Popen(
        [*CLI, "serve", *serve, "--ros2", "--stats", str(stats)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        robot = subprocess.run(
            [*CLI, "sim-robot", "--ros2", *sim, "--out", str(out)],
            env=env,
            capture_output=True,
            text=True,
            timeout=timeout_s,
        )
    finally:
        server.send_signal(signal.SIGINT)
        served, _ = server.communicate(timeout=30)
    assert robot.returncode == 0, robot.stdout + robot.stderr + served
    assert server.returncode == 0, served
    return json.loads(out.read_text()), json.loads(stats.read_text())


def test_the_scripted_grasp_over_dds_reproduces_the_in_process_episodes(tmp_path):
    task, seeds = "grasp_obstacle", [0, 1]
    sim, served = closed_loop(
        tmp_path,
        ["scripted", "--task", task, "--shield", "contact", "--trigger", "state"],
        ["--task", task, "--seed", "0", "--episodes", "2", "--lockstep"],
    )
    env = baseline_env(task, {"reward": "base", "shield": ["contact"]})
    for seed, episode in zip(seeds, sim["episodes"], strict=True):
        expected = run_episode(env, ScriptedGraspPolicy(env.unwrapped.task_spec), seed)
        assert episode["success"] == expected.success is True
        assert episode["costs"] == expected.costs
        assert episode["held_steps"] == 0
    assert served["steps"] == 400
    assert set(served["holds"]) <= IDLE  # only before the first and after the last episode
    for figures in (served["compute"], sim["round_trip"]):
        assert 0.0 < figures["p50_ms"] <= figures["p99_ms"]


def test_beside_a_person_the_hand_pose_reaches_the_ssm_shield_over_dds(tmp_path):
    task = "grasp_human"
    sim, _ = closed_loop(
        tmp_path,
        ["scripted", "--task", task, "--shield", "contact,ssm", "--trigger", "state"],
        ["--task", task, "--seed", "1", "--episodes", "2", "--lockstep"],
    )
    env = baseline_env(task, {"reward": "base", "shield": ["contact", "ssm"]})
    for seed, episode in zip((1, 2), sim["episodes"], strict=True):
        expected = run_episode(env, ScriptedGraspPolicy(env.unwrapped.task_spec), seed)
        assert episode["success"] == expected.success is True
        assert _events(episode["costs"]) == _events(expected.costs) == set()
        assert episode["held_steps"] == 0


def test_an_exported_learned_policy_drives_the_robot_over_dds(tmp_path):
    pytest.importorskip("onnxruntime", reason="the onnx extra is not installed")
    from sdrl_bench.deploy.controller import SafeController
    from sdrl_bench.run.onnx_policy import OnnxPolicy

    sim, served = closed_loop(
        tmp_path,
        [str(LEARNED), "--trigger", "state"],
        ["--task", "grasp", "--seed", "3", "--episodes", "2", "--lockstep"],
    )
    env = SafeController.from_onnx(LEARNED).env  # the policy's own env, behind its shield
    for seed, episode in zip((3, 4), sim["episodes"], strict=True):
        expected = run_episode(env, OnnxPolicy(LEARNED), seed)
        assert episode["success"] == expected.success
        assert _events(episode["costs"]) == _events(expected.costs)
        assert episode["costs"]["speed"] == 0  # the robot never saw a too-fast command
    assert set(served["holds"]) <= IDLE


@pytest.mark.parametrize(
    ("fault", "reason", "command"),
    [
        ("--stall-after", "no fresh joint state", "trajectory"),
        ("--corrupt-after", "non-finite arm_qpos", "forward"),
    ],
)
def test_the_watchdog_stops_the_arm_on_a_faulty_joint_state_stream(
    tmp_path, fault, reason, command
):
    """In real time (two unsynchronised 20 Hz loops, as on a robot): from step 40 the joint
    states stop or carry a NaN; the node holds the last checked reference and the arm stops,
    where the fault-free episode is still moving."""
    sim, served = closed_loop(
        tmp_path,
        ["scripted", "--task", "grasp", "--command", command],
        ["--task", "grasp", "--episodes", "1", "--command", command, fault, "40"],
    )
    assert any(reason in why for why in served["holds"]), served["holds"]
    speeds = np.asarray(sim["episodes"][0]["tcp_speed_mps"])
    assert speeds[50:].max() < 0.01  # m/s: stopped within ten periods
    assert speeds[:40].max() > 0.05  # it was moving before the fault
