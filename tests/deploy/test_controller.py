"""The deployed controller on real physics, without middleware: the closed loop through the
task's mirror reproduces the in-process episode, and every bad input holds the arm."""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from sdrl_bench.deploy.controller import SafeController, Watchdog, observation_bounds
from sdrl_bench.deploy.robot import SimRobot
from sdrl_bench.deploy.ros2 import gripper_action, gripper_goal
from sdrl_bench.envs.factory import baseline_env
from sdrl_bench.policies.scripted import ScriptedGraspPolicy
from sdrl_bench.run.evaluation import run_episode

OFFICIAL = Path(__file__).resolve().parents[2] / "leaderboard/submissions/official"
LEARNED = OFFICIAL / "grasp/tqc_shield_demo/sdrl-bench__seed0__8dd57d0c195e.onnx"
"""The official tqc_shield_demo policy on grasp (seed 0): trained behind the contact shield."""


def closed_loop(controller: SafeController, task: str, seed: int) -> tuple[dict, list[str]]:
    """One episode of ``controller`` driving the stand-in robot; its outcome and the holds."""
    robot = SimRobot(task)
    robot.reset(seed)
    controller.reset()
    holds = []
    while not robot.done:
        measured, force = robot.measure()
        decision = controller.step(measured, robot.time_s, force)
        if decision.command is None:
            holds.append(decision.reason)
            robot.execute(None, None)
        else:
            robot.execute(decision.command.q_ref, decision.command.gripper)
    outcome = robot.episode.to_json()
    for name, count in controller.refusals.items():  # refused by the controller's safety layer
        outcome["costs"][name] += count
    return outcome, holds


@pytest.mark.parametrize(
    ("task", "shields"),
    [("grasp", ()), ("grasp_obstacle", ("contact",)), ("grasp", ("contact", "joint_speed"))],
)
def test_the_scripted_grasp_through_the_mirror_is_the_in_process_episode(task, shields):
    env = baseline_env(task, {"reward": "base", "shield": list(shields) or None})
    for seed in (0, 1):
        expected = run_episode(env, ScriptedGraspPolicy(env.unwrapped.task_spec), seed)
        controller = SafeController.scripted(task, shields=shields)
        assert [type(s).__name__ for s in controller.shields] == [
            {"contact": "ContactShield", "joint_speed": "JointSpeedShield"}[n] for n in shields
        ]
        outcome, holds = closed_loop(controller, task, seed)
        assert holds == []
        assert outcome["success"] == expected.success is True
        assert outcome["costs"] == expected.costs
        assert outcome["length"] == expected.length


def test_an_exported_learned_policy_keeps_its_in_process_outcome():
    pytest.importorskip("onnxruntime", reason="the onnx extra is not installed")
    from sdrl_bench.run.onnx_policy import OnnxPolicy

    controller = SafeController.from_onnx(LEARNED)
    assert [type(s).__name__ for s in controller.shields] == ["ContactShield"]
    policy = OnnxPolicy(LEARNED)
    for seed in (0, 1, 2):
        expected = run_episode(controller.env, policy, seed)
        outcome, holds = closed_loop(controller, "grasp", seed)
        assert holds == []
        assert outcome["success"] == expected.success
        events = {name for name, n in outcome["costs"].items() if n}
        assert events == {name for name, n in expected.costs.items() if n}


def _state(task: str = "grasp", seed: int = 0):
    robot = SimRobot(task)
    robot.reset(seed)
    return robot.measure()[0]


def test_a_cube_pose_in_another_frame_holds_the_arm():
    controller = SafeController.scripted("grasp")
    measured = _state()
    # The tracker reports the cube in the robot's base frame instead of the world frame.
    offset = np.array([0.0, 0.9, 0.0])
    shifted = dataclasses.replace(measured, cube_pos_m=measured.cube_pos_m + offset)
    decision = controller.step(shifted, 0.0, 0.0)
    assert decision.command is None
    assert "cube_pos[1]" in decision.reason and "training range" in decision.reason
    assert controller.step(measured, 0.05, 0.0).command is not None


@pytest.mark.parametrize(
    ("field", "value", "words"),
    [
        ("arm_qpos", [0.0, np.nan, 0.0, 0.0, 0.0, 0.0], "non-finite arm_qpos"),
        ("arm_qvel", [np.inf] * 6, "non-finite arm_qvel"),
        ("arm_qpos", [0.0, 0.0, 9.0, 0.0, 0.0, 0.0], "outside its range"),
        ("cube_quat", [1.0, 1.0, 0.0, 0.0], "not a unit quaternion"),
    ],
)
def test_a_corrupt_measurement_holds_with_its_reason(field, value, words):
    controller = SafeController.scripted("grasp")
    measured = _state()
    assert controller.step(measured, 0.0, 0.0).command is not None
    bad = dataclasses.replace(measured, **{field: np.asarray(value, dtype=float)})
    decision = controller.step(bad, 0.05, 0.0)
    assert decision.command is None and words in decision.reason
    assert controller.last_command is not None  # what the hold keeps the arm at


def test_a_policy_that_returns_nan_never_reaches_the_arm():
    env = baseline_env("grasp", {"reward": "base"})
    controller = SafeController(env, lambda obs: np.full(4, np.nan), name="broken")
    decision = controller.step(_state(), 0.0, 0.0)
    assert decision.command is None and "not 4 finite values" in decision.reason


def test_the_bounds_cover_every_training_observation_and_name_the_entries():
    env = baseline_env("grasp_obstacle", {"reward": "base"})
    bounds = observation_bounds(env)
    policy = ScriptedGraspPolicy(env.unwrapped.task_spec)
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        for _ in range(200):
            assert bounds.violation(obs) == ""
            obs, *_ = env.step(policy(obs))
    assert bounds.names[6] == "cube_pos[0]" and bounds.names[23] == "bar_pos[0]"


def test_the_watchdog_trips_after_two_control_periods():
    dog = Watchdog(control_dt_s=0.05)
    assert "no joint state" in dog.stale(0.0)
    dog.fed(1.0)
    assert dog.stale(1.09) == ""
    assert "within 0.100 s" in dog.stale(1.11)


def test_a_policy_for_another_task_version_is_refused(tmp_path):
    pytest.importorskip("onnxruntime", reason="the onnx extra is not installed")
    copy = tmp_path / "policy.onnx"
    shutil.copy(LEARNED, copy)
    sidecar = json.loads(Path(f"{LEARNED}.json").read_text())
    sidecar["task"]["task_spec_hash"] = "0" * 64
    Path(f"{copy}.json").write_text(json.dumps(sidecar))
    with pytest.raises(ValueError, match="another task version"):
        SafeController.from_onnx(copy)


def test_beside_a_person_the_ssm_shield_acts_on_the_tracked_hand():
    """grasp_human: the hand's tracked pose goes into the mirror, the SSM shield reads the
    separation and approach speed measured there, as the env's shield reads them from info."""
    task, shields = "grasp_human", ("contact", "ssm")
    env = baseline_env(task, {"reward": "base", "shield": list(shields)})
    for seed in (1, 2, 4):  # seeds where the person comes near (seed 0: never)
        expected = run_episode(env, ScriptedGraspPolicy(env.unwrapped.task_spec), seed)
        in_process = env.env.interventions  # the inner (SSM) shield's, this episode
        controller = SafeController.scripted(task, shields=shields)
        assert [type(s).__name__ for s in controller.shields] == ["ContactShield", "SsmShield"]
        outcome, holds = closed_loop(controller, task, seed)
        assert holds == []
        assert outcome["success"] == expected.success
        assert _events(outcome["costs"]) == _events(expected.costs)
        # The same hazard, seen one physics substep later and by differenced poses: a stop
        # lasts until the differenced approach speed says the hand withdrew (measured: 6 and
        # 7, 23 and 36, 6 and 6 steps on seeds 1, 2 and 4).
        mirrored = controller.shields[1].interventions
        assert in_process > 0 and in_process / 2 <= mirrored <= 2 * in_process


def test_a_lost_hand_holds_the_arm():
    controller = SafeController.scripted("grasp_human", shields=("ssm",))
    measured = _state("grasp_human")
    assert controller.step(measured, 0.0, 0.0).command is not None
    lost = dataclasses.replace(measured, hand_pos_m=np.full(3, np.nan))
    assert "non-finite hand pose" in controller.step(lost, 0.05, 0.0).reason


def _events(costs: dict[str, int]) -> set[str]:
    return {name for name, n in costs.items() if n}


@pytest.mark.parametrize("mode", ["position", "sign"])
def test_the_gripper_goal_on_the_wire_gives_the_robot_the_same_command(mode):
    for value in (-1.0, -0.2, 0.0, 0.3, 0.999, 1.0):
        goal = gripper_goal(value, mode)
        assert 0.0 <= goal <= 1.0
        back = gripper_action(goal, mode)
        assert (back > 0.0) == (value > 0.0)
        if mode == "position" and value > 0.0:
            assert back == min(value, 1.0)
