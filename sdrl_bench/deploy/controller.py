"""The controller that drives a robot with a trained policy: the task's own observation, safety
layer and shields, run beside a robot it does not simulate, with a watchdog.

One control step (``SafeController.step``): the measured joint and object states go into the
task's MuJoCo model (``Simulator.mirror``: kinematics and contacts, no physics), the task's own
``observation`` code builds the policy's input, the policy acts, the policy's shields filter the
action (the contact shield's pressing rule reads the measured contact force), and the task's
safety layer (``Simulator.plan``: workspace, IK, joint-speed rule) turns it into a joint
reference. Nothing here is a second implementation of the env: a change to the task's
arithmetic changes what the robot gets.

The controller holds (``Decision.command`` is None, with the reason) instead of commanding the
arm when an input is non-finite, a joint angle lies outside the model's range, the observation
lies outside the task's training range (``observation_bounds``), the policy's action is not
finite, or the planned reference fails its checks. ROS-free: ``sdrl_bench.deploy.ros2`` wires
it to topics.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sdrl_bench.envs.contact_shield import ContactShield
from sdrl_bench.envs.joint_speed_shield import JointSpeedShield
from sdrl_bench.envs.physics.sim import JointCommand, MeasuredState, SimStep
from sdrl_bench.envs.shield import SsmShield
from sdrl_bench.envs.shield_base import Shield

Policy = Callable[[np.ndarray], np.ndarray]

POSITION_MARGIN_M = 0.03
"""How far (m) outside the task's workspace box and placement region an observed position may
lie before the controller holds: the TCP lags its reference and a pushed cube slides."""
SPEED_FACTOR = 3.0
"""Observed speeds may reach this multiple of the largest commanded TCP speed."""
HAND_SPEED_MPS = 2.0
"""The largest hand speed a tracker may report (m/s): ISO 13855's hand speed."""
HAND_REACH_M = 1.0
"""How far (m) outside the workspace box the person's hand may be seen."""


@dataclass(frozen=True)
class Decision:
    """One control step's outcome: a checked joint command, or a hold and why."""

    command: JointCommand | None
    """The joint reference to send; None: hold (send nothing new)."""
    reason: str = ""
    """Why the controller holds ('' when it commands)."""
    observation: np.ndarray | None = None
    action: np.ndarray | None = None
    """The policy's action, before the shields."""
    executed: np.ndarray | None = None
    """The action after the shields: what the safety layer planned from."""


@dataclass
class Bounds:
    """Per observation entry, the range (low, high) the task trains in; NaN: unchecked."""

    low: np.ndarray
    high: np.ndarray
    names: list[str] = field(default_factory=list)

    def violation(self, obs: np.ndarray) -> str:
        """'' when ``obs`` lies within the bounds, else the first entry that does not."""
        outside = np.flatnonzero((obs < self.low) | (obs > self.high))
        if outside.size == 0:
            return ""
        i = int(outside[0])
        return (
            f"observation {self.names[i]} = {obs[i]:.4g} outside the task's training range "
            f"[{self.low[i]:.4g}, {self.high[i]:.4g}]"
        )


def arm_joint_range(sim: Any) -> np.ndarray:
    """The arm joints' (low, high) angles in the model (rad), base to wrist."""
    return sim.model.jnt_range[sim.model.dof_jntid[sim.index.arm_dof_adr]]


def observation_bounds(env: Any) -> Bounds:
    """The region the task's observations come from in training, from its spec: the TCP in
    the workspace box, the bar in its placement region, the cube in its region or (carried) in
    the workspace box, speeds up to ``SPEED_FACTOR`` times the largest commanded TCP speed, joint
    angles in the model's range, flags in [0, 1]; each position widened by
    ``POSITION_MARGIN_M``. An object pose in the wrong frame, a unit slip or a cube the camera
    lost land outside it."""
    base = env.unwrapped
    spec, sim = base.task_spec, base.sim
    layout = base.task.observation_layout()
    size = int(layout[-1]["stop"])
    low, high = np.full(size, -np.inf), np.full(size, np.inf)
    names = [""] * size
    margin = POSITION_MARGIN_M
    box_low = np.asarray(spec.control.workspace_low_m) - margin
    box_high = np.asarray(spec.control.workspace_high_m) + margin
    rand = spec.randomisation
    center = np.asarray([*rand.cube_region_center_m, 0.0])
    half = np.asarray([*rand.cube_region_size_m, 0.0]) / 2 + margin
    region_low, region_high = center - half, center + half
    table_top = spec.scene.table_raise_m
    speed = SPEED_FACTOR * spec.control.max_tcp_step_m / spec.sim.control_dt_s
    jnt = arm_joint_range(sim)
    for block in layout:
        start, stop, name = int(block["start"]), int(block["stop"]), str(block["name"])
        names[start:stop] = [f"{name}[{i}]" for i in range(stop - start)]
        if name == "tcp_pos":
            low[start:stop], high[start:stop] = box_low, box_high
        elif name == "bar_pos":
            low[start:stop], high[start:stop] = region_low, region_high
            low[start + 2], high[start + 2] = table_top - margin, table_top + 1.0
        elif name == "cube_pos":  # on the table in its region, or carried in the workspace
            low[start:stop] = np.minimum(region_low, box_low)
            high[start:stop] = np.maximum(region_high, box_high)
            low[start + 2] = table_top - margin
        elif name == "hand_pos":  # the person stands across the table
            low[start:stop], high[start:stop] = box_low - HAND_REACH_M, box_high + HAND_REACH_M
        elif name == "hand_vel":
            low[start:stop], high[start:stop] = -HAND_SPEED_MPS, HAND_SPEED_MPS
        elif block["unit"] == "m/s":
            low[start:stop], high[start:stop] = -speed, speed
        elif name == "arm_qpos":
            low[start:stop], high[start:stop] = jnt[:, 0], jnt[:, 1]
        elif block["unit"] == "1":
            low[start:stop], high[start:stop] = 0.0, 1.0
    return Bounds(low=low, high=high, names=names)


class SafeController:
    """A policy, the env it was trained in (its shields included), and the per-step checks.

    ``env`` is the training env (``baseline_env``); only its task, model and shields are used,
    never its physics. ``policy`` maps an observation to an action in [-1, 1]^4."""

    def __init__(self, env: Any, policy: Policy, *, name: str = "policy") -> None:
        self.env = env
        self.name = name
        base = env.unwrapped
        spec = base.task_spec
        layers = []
        layer = env
        while hasattr(layer, "env"):
            if hasattr(layer, "observation_block"):
                raise ValueError(
                    f"{name}: a policy whose observation carries a safety budget (Sauté) needs "
                    "the episode's cost stream; the controller does not deploy it"
                )
            if isinstance(layer, Shield):
                if not isinstance(layer, ContactShield | SsmShield | JointSpeedShield):
                    raise ValueError(
                        f"{name}: the controller does not deploy the {layer.NAME} shield"
                    )
                layers.append(layer)
            layer = layer.env
        self.shields: list[Shield] = layers
        """The policy's shields, outside in (the order they filter an action in)."""
        self.spec = spec
        self.sim = base.sim
        self.task = base.task
        self.policy = policy
        self.bounds = observation_bounds(env)
        jnt = arm_joint_range(self.sim)
        self._joint_low, self._joint_high = jnt[:, 0], jnt[:, 1]
        self._started = False
        self._last_cube: tuple[float, np.ndarray] | None = None
        self._last_hand: tuple[float, np.ndarray] | None = None
        self._gripper_cmd = -1.0
        self.last_command: JointCommand | None = None
        """The last reference sent (what a hold keeps the arm at); None before the first."""
        self.refusals = {"ik": 0, "speed": 0}
        """Commands the safety layer refused this episode (the env's ``ik`` and ``speed``)."""

    @classmethod
    def from_onnx(
        cls, path: Path | str, *, shields: tuple[str, ...] | None = None
    ) -> SafeController:
        """The exported policy ``path`` with the env its sidecar records (task, overrides and
        the baseline's shields; ``shields`` replaces them, ``()`` for none)."""
        from sdrl_bench.envs.factory import baseline_env
        from sdrl_bench.run.export import load_sidecar
        from sdrl_bench.run.onnx_policy import OnnxPolicy

        sidecar = load_sidecar(Path(path))
        baseline = dict(sidecar["training_run"]["baseline"])
        if shields is not None:
            baseline["shield"] = list(shields) or None
        task = sidecar["task"]
        env = baseline_env(task["name"], baseline, overrides=task["overrides"] or None)
        if env.unwrapped.task_spec.spec_hash != task["task_spec_hash"]:
            raise ValueError(
                f"{path}: trained on task {task['name']} with spec hash "
                f"{task['task_spec_hash'][:12]}, this package's is "
                f"{env.unwrapped.task_spec.spec_hash[:12]} (another task version)"
            )
        onnx = OnnxPolicy(path)
        return cls(env, lambda obs: onnx.predict(obs)[0], name=Path(path).name)

    @classmethod
    def scripted(cls, task: str, *, shields: tuple[str, ...] = ()) -> SafeController:
        """The scripted reference grasp on ``task``, behind ``shields``."""
        from sdrl_bench.envs.factory import baseline_env
        from sdrl_bench.policies.scripted import ScriptedGraspPolicy

        env = baseline_env(task, {"reward": "base", "shield": list(shields) or None})
        return cls(env, ScriptedGraspPolicy(env.unwrapped.task_spec), name="scripted")

    def reset(self) -> None:
        """A new episode: the next measurement sets the references (``Simulator.start_from``)."""
        self._started = False
        self._last_cube = None
        self._gripper_cmd = -1.0
        self.last_command = None
        self.refusals = {"ik": 0, "speed": 0}
        self._last_hand: tuple[float, np.ndarray] | None = None
        for shield in self.shields:
            shield.clear()

    def check(self, measured: MeasuredState) -> str:
        """'' when the measurement can be used, else why not."""
        for name in ("arm_qpos", "arm_qvel", "finger_qpos", "finger_qvel", "cube_pos_m"):
            values = np.asarray(getattr(measured, name), dtype=float)
            if not np.all(np.isfinite(values)):
                return f"non-finite {name} in the measurement: {values.tolist()}"
        quat = np.asarray(measured.cube_quat, dtype=float)
        if not (np.all(np.isfinite(quat)) and abs(float(quat @ quat) - 1.0) < 1e-3):
            return f"cube orientation {quat.tolist()} is not a unit quaternion"
        if measured.obstacle_pos_m is not None and not np.all(np.isfinite(measured.obstacle_pos_m)):
            return "non-finite bar position in the measurement"
        if self.spec.scene.human is not None:
            if measured.hand_pos_m is None or measured.hand_quat is None:
                return "no pose of the person's hand"
            hand = np.concatenate([measured.hand_pos_m, measured.hand_quat])
            if not np.all(np.isfinite(hand)):
                return "non-finite hand pose in the measurement"
        q = np.asarray(measured.arm_qpos, dtype=float)
        outside = np.flatnonzero((q < self._joint_low) | (q > self._joint_high))
        if outside.size:
            i = int(outside[0])
            return f"arm joint {i} at {q[i]:.4g} rad, outside its range"
        return ""

    def step(self, measured: MeasuredState, stamp_s: float, contact_force_n: float) -> Decision:
        """One control step from a measurement taken at ``stamp_s`` (s, the robot's clock),
        with the largest measured contact force ``contact_force_n`` (N)."""
        problem = self.check(measured)
        if not problem and not math.isfinite(contact_force_n):
            problem = f"non-finite contact force {contact_force_n}"
        if problem:
            return Decision(command=None, reason=problem)
        measured = self._with_velocities(measured, stamp_s)
        if not self._started:
            self.sim.start_from(measured)
            self._started = True
        contacts = self.sim.mirror(measured)
        closed = self._gripper_cmd > 0.0
        grasped = self.task.is_grasped(_measured_step(contacts, closed))
        obs = self.task.observation(grasped)
        outside = self.bounds.violation(obs)
        if outside:
            return Decision(command=None, reason=outside, observation=obs)
        action = np.asarray(self.policy(obs), dtype=np.float64).reshape(-1)
        if action.shape != (4,) or not np.all(np.isfinite(action)):
            return Decision(
                command=None, reason=f"the policy's action {action.tolist()} is not 4 finite values"
            )
        executed = np.clip(action, -1.0, 1.0)
        for shield in self.shields:
            if isinstance(shield, SsmShield):
                separation, approach = self.sim.separation_and_approach()
                shield.observe(separation_m=separation, human_speed_mps=approach)
                executed = shield.filter(executed)[0]
            elif isinstance(shield, JointSpeedShield):  # reads the safety layer's reference
                executed = shield.filter(executed)[0]
            else:  # ContactShield (the constructor admits no other)
                shield.observe(grasped=grasped, contact_force_n=float(contact_force_n))
                executed = shield.filter(executed)
        command = self.sim.plan(executed)
        self.sim.ramp_gripper(command.gripper)
        self._gripper_cmd = command.gripper
        self.refusals["ik"] += command.ik_failed
        self.refusals["speed"] += command.joint_speed_exceeded
        q = np.asarray(command.q_ref, dtype=float)
        if not (
            np.all(np.isfinite(q))
            and np.all(q >= self._joint_low)
            and np.all(q <= self._joint_high)
        ):
            return Decision(command=None, reason=f"planned reference {q.tolist()} failed its check")
        self.last_command = command
        self._last_cube = (stamp_s, measured.cube_pos_m)
        if measured.hand_pos_m is not None:
            self._last_hand = (stamp_s, measured.hand_pos_m)
        return Decision(command=command, observation=obs, action=action, executed=executed)

    def _with_velocities(self, measured: MeasuredState, stamp_s: float) -> MeasuredState:
        """The cube's and the hand's velocities by differencing their positions from the last
        accepted ones over the stamps (a pose tracker reports none); zero at the first
        measurement of an episode."""
        cube = np.asarray(measured.cube_pos_m, dtype=float)
        hand = None if measured.hand_pos_m is None else np.asarray(measured.hand_pos_m, float)
        return dataclasses.replace(
            measured,
            cube_pos_m=cube,
            cube_vel_mps=_velocity(self._last_cube, cube, stamp_s),
            hand_pos_m=hand,
            hand_vel_mps=None if hand is None else _velocity(self._last_hand, hand, stamp_s),
        )


def _velocity(last: tuple[float, np.ndarray] | None, now: np.ndarray, stamp_s: float) -> np.ndarray:
    if last is None or stamp_s <= last[0]:
        return np.zeros(3)
    return (now - last[1]) / (stamp_s - last[0])


def _measured_step(contacts: Any, gripper_closed_cmd: bool) -> SimStep:
    """The parts of a ``SimStep`` that the task's grasp test reads, from a mirrored state."""
    return SimStep(
        ik_failed=False,
        joint_speed_exceeded=False,
        commanded_joint_speed_radps=0.0,
        gripper_closed_cmd=gripper_closed_cmd,
        tcp_moved_m=0.0,
        contacts=contacts,
        tcp_speed_mps=0.0,
        diverged=False,
    )


class Watchdog:
    """Trips when the newest joint state is older than ``periods`` control periods."""

    def __init__(self, control_dt_s: float, periods: float = 2.0) -> None:
        self.timeout_s = periods * control_dt_s
        self.last_s: float | None = None

    def fed(self, now_s: float) -> None:
        self.last_s = now_s

    def forget(self) -> None:
        """A new episode: no joint state of it yet."""
        self.last_s = None

    def stale(self, now_s: float) -> str:
        """'' while fresh; else why (no state yet, or how old the newest is)."""
        if self.last_s is None:
            return "no joint state received yet"
        if now_s - self.last_s > self.timeout_s:
            return f"no fresh joint state within {self.timeout_s:.3f} s"
        return ""
