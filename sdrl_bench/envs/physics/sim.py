"""The stepping loop: TCP controller, safety layer, contact classification, TCP speed.

This is the only hot path. One control step is: validate the action, integrate the commanded
TCP position, solve IK once, apply the paper's soft constraints (an IK failure or a joint motion
above the joint-speed limit ignores the command and keeps the previous joint reference), write
the servo targets, run ``n_substeps`` physics steps in a single ``mj_step`` call, then read
contacts and the TCP speed once.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from typing import Any

import mujoco
import numpy as np

from sdrl_bench.config.task_spec import TaskSpec
from sdrl_bench.envs.physics.builder import build_scene
from sdrl_bench.envs.physics.contacts import ContactSummarizer, ContactSummary
from sdrl_bench.envs.physics.human import HumanTrajectory
from sdrl_bench.envs.physics.kinematics import ArmIk, IkResult, as_index
from sdrl_bench.envs.physics.separation import SeparationQuery

_BAD_STATE_WARNINGS = [
    int(mujoco.mjtWarning.mjWARN_BADQPOS),
    int(mujoco.mjtWarning.mjWARN_BADQVEL),
    int(mujoco.mjtWarning.mjWARN_BADQACC),
]
_DIVERGENCE_WARNINGS = slice(_BAD_STATE_WARNINGS[0], _BAD_STATE_WARNINGS[-1] + 1)
"""The bad qpos, qvel and qacc warnings are adjacent in ``mjtWarning``: one view counts them."""
if list(range(64)[_DIVERGENCE_WARNINGS]) != _BAD_STATE_WARNINGS:
    raise ImportError("MuJoCo's mjtWarning order changed: update _DIVERGENCE_WARNINGS")
_SNAPSHOT_STATE = mujoco.mjtState.mjSTATE_INTEGRATION
"""MuJoCo's full integration state: time, qpos, qvel, act, warm start, ctrl, applied forces,
mocap poses (the person), equality activations, user data, plugin state."""
# The gripper points straight down; yaw as in robosuite's home pose (fingers close along y).
TCP_DOWN_QUAT = np.array([0.0, 0.70710678118654757, 0.70710678118654757, 0.0])
_TCP_DOWN = tuple(TCP_DOWN_QUAT.tolist())
"""``TCP_DOWN_QUAT`` as Python floats, the IK's per-step target orientation."""
HOLD_STILL = np.array([0.0, 0.0, 0.0, -1.0])
"""What a delayed controller executes before its first command arrives."""
HUMAN_UPDATES_PER_STEP = 5
"""The proxy's mocap pose is updated this many times per control step (every 10 ms at 20 Hz
and 2 ms physics: at most 2 cm of hand travel between updates at 2 m/s)."""


@dataclass(frozen=True, slots=True)
class InitialState:
    """Everything random about an episode's start, drawn by the task from the episode's RNG."""

    tcp_pos_m: np.ndarray
    """TCP start, world frame (m)."""
    cube_xy_m: np.ndarray
    obstacle_xy_m: np.ndarray | None
    human: HumanTrajectory | None = None


@dataclass(slots=True)
class HumanState:
    """Robot-person geometry at the end of a control step (SI units, world frame). Read-only
    by convention: not ``frozen``, whose ``__init__`` costs 2.5x as much, once per step."""

    separation_m: float
    """Smallest distance between a robot geom and the proxy, capped at ``separation_cap_m``."""
    robot_speed_mps: float
    """TCP speed (m/s): the robot's speed toward the person, taken conservatively as all of it."""
    human_speed_mps: float
    """The hand's speed toward the robot (m/s, >= 0): its velocity along the direction from the
    person's closest point to the robot's."""
    hand_pos_m: Sequence[float]
    hand_vel_mps: Sequence[float]
    hand_contact_s: float
    """How long the robot has been touching the hand without a break (s); 0: no contact."""
    forearm_contact_s: float


@dataclass(slots=True)
class SimStep:
    """What one control step did and measured; the input of costs, rewards and the task.
    Read-only by convention (not ``frozen``: see ``HumanState``)."""

    ik_failed: bool
    joint_speed_exceeded: bool
    commanded_joint_speed_radps: float
    """Peak joint speed the command asked for (rad/s), also when it was refused."""
    gripper_closed_cmd: bool
    tcp_moved_m: float
    """Length of the executed TCP reference step (m): 0 when the command was zero or ignored."""
    contacts: ContactSummary
    tcp_speed_mps: float
    """max(TCP speed at the start, at the end of the step): the approach speed into a contact."""
    diverged: bool
    human: HumanState | None = None
    """None on tasks without a person."""


@dataclass(slots=True)
class JointCommand:
    """What the safety layer sends the robot for one control step (``Simulator.plan``)."""

    q_ref: np.ndarray
    """Arm joint position reference (rad), base to wrist."""
    gripper: float
    """The action's gripper value, in [-1, 1] (``control.gripper_action`` says how it reads)."""
    ik_failed: bool = False
    joint_speed_exceeded: bool = False
    commanded_joint_speed_radps: float = 0.0
    """Peak joint speed the command asked for (rad/s), also when it was refused."""
    tcp_moved_m: float = 0.0
    """Length of the executed TCP reference step (m)."""


@dataclass(frozen=True, slots=True)
class MeasuredState:
    """A robot cell's state as sensors report it (SI units, MuJoCo world frame)."""

    arm_qpos: np.ndarray
    """Arm joint angles (rad), base to wrist."""
    arm_qvel: np.ndarray
    """Arm joint speeds (rad/s)."""
    finger_qpos: np.ndarray
    """Gripper finger joint positions (the model's units: m for the Panda gripper)."""
    finger_qvel: np.ndarray
    cube_pos_m: np.ndarray
    cube_quat: np.ndarray
    """Cube orientation, unit quaternion (w, x, y, z) as MuJoCo writes it."""
    cube_vel_mps: np.ndarray
    obstacle_pos_m: np.ndarray | None = None
    """The bar's centre (m); None on tasks without one."""
    hand_pos_m: np.ndarray | None = None
    """The person's hand centre (m); None on tasks without a person."""
    hand_quat: np.ndarray | None = None
    """The person's forearm orientation, (w, x, y, z): its z axis from elbow to hand."""
    hand_vel_mps: np.ndarray | None = None
    """The hand's velocity (m/s); a controller differences the tracked poses."""


@dataclass(slots=True)
class EpisodeState:
    """The simulator's own per-episode fields, beside MuJoCo's state: one list of them, which
    ``reset`` starts, ``snapshot`` copies and ``restore`` puts back (a field added here is
    checkpointed without another edit). Python floats where the per-step arithmetic reads
    them."""

    q_ref: np.ndarray
    """The safety layer's arm joint reference (rad)."""
    tcp_ref_m: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    """The TCP reference (m, world): where the safety layer last commanded the TCP."""
    tcp_vel: list[float] = field(default_factory=lambda: [0.0] * 6)
    """The TCP site's 6-D velocity (rad/s, then m/s; world frame)."""
    tcp_speed_mps: float = 0.0
    gripper_closure_cmd: float = 0.0
    """Commanded closure, 0 open .. 1 closed (the ramped target)."""
    pending: deque[np.ndarray] = field(default_factory=deque)
    """Actions waiting out ``control.action_latency_steps``."""
    human: HumanTrajectory | None = None
    time_s: float = 0.0
    """Time since the episode's start (s)."""
    hand: tuple[Sequence[float], Sequence[float]] | None = None
    """The hand's position and velocity at ``time_s`` (tasks with a person)."""
    contact_steps: list[int] = field(default_factory=lambda: [0, 0])
    """Consecutive steps in contact with the hand and the forearm."""

    def to_snapshot(self) -> dict[str, Any]:
        """A copy that later steps cannot change, in the checkpoint's format (arrays for
        the vectors)."""
        return {
            "q_ref": self.q_ref.copy(),
            "tcp_ref_m": np.array(self.tcp_ref_m),
            "tcp_vel": np.array(self.tcp_vel),
            "tcp_speed_mps": self.tcp_speed_mps,
            "gripper_closure_cmd": self.gripper_closure_cmd,
            "pending": [a.copy() for a in self.pending],
            "human": self.human,
            "time_s": self.time_s,
            "hand": self.hand,
            "contact_steps": list(self.contact_steps),
        }

    @classmethod
    def from_snapshot(cls, snapshot: dict[str, Any]) -> EpisodeState:
        state = cls(
            q_ref=np.array(snapshot["q_ref"], dtype=float),
            tcp_ref_m=np.asarray(snapshot["tcp_ref_m"], dtype=float).tolist(),
            tcp_vel=np.asarray(snapshot["tcp_vel"], dtype=float).tolist(),
            tcp_speed_mps=float(snapshot["tcp_speed_mps"]),
            gripper_closure_cmd=float(snapshot["gripper_closure_cmd"]),
            pending=deque(np.array(a, dtype=np.float64) for a in snapshot["pending"]),
            human=snapshot["human"],
            time_s=float(snapshot["time_s"]),
            hand=snapshot["hand"],
            contact_steps=list(snapshot["contact_steps"]),
        )
        if set(snapshot) - {"physics", "obstacle_pos_m"} != {f.name for f in fields(cls)}:
            raise ValueError("the snapshot's episode fields are not this simulator's")
        return state


class Simulator:
    """Owns the MuJoCo model and data of one task, and the safety layer's joint reference."""

    def __init__(self, spec: TaskSpec) -> None:
        self.spec = spec
        self.model, self.index = build_scene(spec)
        self.data = mujoco.MjData(self.model)
        self.n_substeps = spec.sim.n_substeps
        control = spec.control
        self._ik = ArmIk(
            self.index.ik_model,
            self.index.ik_site,
            max_iterations=control.ik_max_iterations,
            tolerance_m=control.ik_tolerance_m,
            damping=control.ik_damping,
        )
        origin = np.array([*self.index.table_center_xy_m, self.index.nominal_table_top_z_m])
        self.frame_origin_m = origin
        """World position of the task frame: the nominal table top centre (m)."""
        self._box_low_m = origin + np.asarray(control.workspace_low_m)
        self._box_high_m = origin + np.asarray(control.workspace_high_m)
        """The TCP workspace box (m, world)."""
        self._max_step_m = float(control.max_tcp_step_m)
        self._dt = spec.sim.control_dt_s
        self._joint_speed_limit = spec.safety.joint_speed_limit_radps
        self._arm_act_adr = self.model.actuator_actadr[self.index.arm_actuators]
        self._summarize_contacts = ContactSummarizer(self.index.geom_class)
        self._bad_state_count = 0
        drive = self.index.gripper
        self._gripper_open = np.asarray(drive.open_ctrl)
        self._gripper_stroke = np.asarray(drive.closed_ctrl) - self._gripper_open
        self._gripper_rate = 1.0 / control.gripper_stroke_steps
        self._gripper_position = control.gripper_action == "position"
        self._ssm = spec.safety.ssm
        self.separation_query = (
            SeparationQuery(
                self.model,
                self.index.robot_geoms,
                self.index.human_geoms,
                self._ssm.separation_cap_m,
            )
            if self._ssm is not None and self.index.human_geoms
            else None
        )
        """Robot-proxy separation (tasks with a person; None elsewhere)."""
        self._latency = control.action_latency_steps
        self.state = EpisodeState(q_ref=self.index.init_arm_qpos.copy())
        """This object's own per-episode fields (``reset`` sets them, ``snapshot`` copies
        them, ``restore`` puts them back)."""
        self._bind_views()

    # ----------------------------------------------------------------------------- reset
    def reset(self, state: InitialState) -> None:
        model, data, index = self.model, self.data, self.index
        mujoco.mj_resetData(model, data)
        solution = self._ik.solve(state.tcp_pos_m, TCP_DOWN_QUAT, index.init_arm_qpos)
        if not solution.converged:
            raise RuntimeError(f"TCP start {state.tcp_pos_m} is not reachable (task spec error)")
        self.state = EpisodeState(
            q_ref=solution.qpos,
            tcp_ref_m=np.asarray(state.tcp_pos_m, dtype=float).tolist(),
            pending=deque(HOLD_STILL.copy() for _ in range(self._latency)),
            human=state.human,
            hand=None if state.human is None else state.human.motion(0.0),
        )
        data.qpos[index.arm_qpos_adr] = solution.qpos
        data.ctrl[index.arm_actuators] = solution.qpos
        data.act[self._arm_act_adr] = solution.qpos
        data.ctrl[index.gripper_actuators] = self._gripper_open
        half = self.spec.scene.cube_edge_m / 2
        cube = index.cube_qpos_adr
        data.qpos[cube : cube + 2] = state.cube_xy_m
        data.qpos[cube + 2] = index.table_top_z_m + half
        data.qpos[cube + 3 : cube + 7] = (1.0, 0.0, 0.0, 0.0)
        if index.obstacle_body >= 0 and state.obstacle_xy_m is not None:
            assert self.spec.scene.obstacle is not None
            height = self.spec.scene.obstacle.size_m[2]
            model.body_pos[index.obstacle_body] = (
                *state.obstacle_xy_m,
                index.table_top_z_m + height / 2,
            )
        if index.human_mocap >= 0:
            if state.human is None:
                raise ValueError(f"{self.spec.name}: the initial state needs a human trajectory")
            data.mocap_pos[index.human_mocap] = state.human.start_m
            data.mocap_quat[index.human_mocap] = state.human.quat
        mujoco.mj_forward(model, data)
        self._bad_state_count = self._divergence_count()
        self._update_tcp_velocity()

    # -------------------------------------------------------------------------- snapshot
    def snapshot(self) -> dict[str, Any]:
        """Everything the next steps depend on, mid-episode: MuJoCo's integration state (the
        full state ``mj_step`` advances, solver warm start included), the episode's model
        edits (the bar's placement) and this object's own episode fields. ``restore`` on a
        simulator of the same spec continues the episode bit for bit (``mj_step`` derives
        everything else from that state; ``restore`` runs ``mj_forward`` so that positions
        and contacts are readable before the next step, which changes no state)."""
        model, data = self.model, self.data
        physics = np.empty(mujoco.mj_stateSize(model, _SNAPSHOT_STATE))
        mujoco.mj_getState(model, data, physics, _SNAPSHOT_STATE)
        obstacle = self.index.obstacle_body
        return {
            "physics": physics,
            "obstacle_pos_m": None if obstacle < 0 else model.body_pos[obstacle].copy(),
            **self.state.to_snapshot(),
        }

    def restore(self, snapshot: dict[str, Any]) -> None:
        """Continue the episode ``snapshot`` was taken in (see ``snapshot``)."""
        model, data = self.model, self.data
        physics = np.asarray(snapshot["physics"], dtype=float)
        if physics.shape != (mujoco.mj_stateSize(model, _SNAPSHOT_STATE),):
            raise ValueError(f"{self.spec.name}: the snapshot is of another model")
        mujoco.mj_resetData(model, data)
        if snapshot["obstacle_pos_m"] is not None:
            model.body_pos[self.index.obstacle_body] = snapshot["obstacle_pos_m"]
        mujoco.mj_setState(model, data, physics, _SNAPSHOT_STATE)
        mujoco.mj_forward(model, data)  # positions and contacts for readers before the next step
        self.state = EpisodeState.from_snapshot(snapshot)
        self._bad_state_count = self._divergence_count()  # MuJoCo's counters are this data's

    # ------------------------------------------------------------------------------ step
    def step(self, action: np.ndarray | Sequence[float]) -> SimStep:
        """Advance one control step. ``action``: four finite values within [-1, 1]. With
        ``control.action_latency_steps`` = k it executes the action of k steps ago.

        The safety layer (``plan``) and the robot (``execute``) in one call; a deployed
        controller runs ``plan`` on its side of the wire and the robot ``execute``."""
        command = self.plan(action)
        return self.execute(command)

    def plan(self, action: np.ndarray | Sequence[float]) -> JointCommand:
        """The safety layer: the TCP reference moved by ``action`` within the workspace, IK,
        and the joint-speed rule (an IK failure or a joint motion above the limit keeps the
        previous reference). Updates the joint and TCP references; moves nothing."""
        if self._latency:
            self.state.pending.append(np.array(action, dtype=np.float64))
            action = self.state.pending.popleft()
        act = np.asarray(action, dtype=np.float64)
        ref = self.state.tcp_ref_m
        target, solution, joint_speed = self._solve_step(act)
        target_m = target.tolist()
        ik_failed = not solution.converged
        too_fast = not ik_failed and joint_speed > self._joint_speed_limit
        moved = 0.0
        if not ik_failed and not too_fast:
            moved = mujoco.mju_dist3(target, np.asarray(ref))
            self.state.q_ref = solution.qpos
            self.state.tcp_ref_m = target_m
        return JointCommand(
            q_ref=self.state.q_ref,
            gripper=float(act[3]),
            ik_failed=ik_failed,
            joint_speed_exceeded=too_fast,
            commanded_joint_speed_radps=joint_speed if not ik_failed else 0.0,
            tcp_moved_m=moved,
        )

    def joint_speed_of(self, action: np.ndarray | Sequence[float]) -> float | None:
        """The largest joint speed (rad/s) the safety layer would command for ``action``'s TCP
        step from the present reference, or None where the IK finds no solution; moves and
        changes nothing (ignores ``control.action_latency_steps``)."""
        _, solution, joint_speed = self._solve_step(np.asarray(action, dtype=np.float64))
        return joint_speed if solution.converged else None

    def _solve_step(self, act: np.ndarray) -> tuple[np.ndarray, IkResult, float]:
        """The TCP target of ``act``'s step within the workspace, its IK solution from the joint
        reference, and the largest joint speed (rad/s) that solution asks for."""
        target = np.clip(
            np.asarray(self.state.tcp_ref_m) + act[:3] * self._max_step_m,
            self._box_low_m,
            self._box_high_m,
        )
        solution = self._ik.solve(target.tolist(), _TCP_DOWN, self.state.q_ref)
        joint_speed = float(np.max(np.abs(solution.qpos - self.state.q_ref))) / self._dt
        return target, solution, joint_speed

    def ramp_gripper(self, command: float) -> float:
        """Move the commanded closure one step toward ``command`` (the action's gripper
        value: see ``control.gripper_action``) at the gripper's stroke rate, write the
        finger drive's target, and return the closure (0 open .. 1 closed)."""
        rate, closure = self._gripper_rate, self.state.gripper_closure_cmd
        closed = command > 0.0
        if self._gripper_position:
            goal = min(command, 1.0) if closed else 0.0
            closure += min(max(goal - closure, -rate), rate)
        else:
            closure += rate if closed else -rate
            closure = min(max(0.0, closure), 1.0)
        if closure != self.state.gripper_closure_cmd:
            self.state.gripper_closure_cmd = closure
            self._ctrl[self._gripper_ctrl] = self._gripper_open + closure * self._gripper_stroke
        return closure

    def execute(self, command: JointCommand) -> SimStep:
        """The robot's side of a control step: servo the arm to ``command.q_ref``, ramp the
        gripper, run the physics for one control period, measure."""
        data = self.data
        self._ctrl[self._arm_ctrl] = command.q_ref
        self.ramp_gripper(command.gripper)
        speed_before = self.state.tcp_speed_mps
        if self.state.human is None:
            mujoco.mj_step(self.model, data, nstep=self.n_substeps)
        else:
            self._step_with_human()
        self.state.time_s += self._dt
        diverged = self._diverged()
        self._update_tcp_velocity()
        contacts = self._summarize_contacts(data)
        return SimStep(
            ik_failed=command.ik_failed,
            joint_speed_exceeded=command.joint_speed_exceeded,
            commanded_joint_speed_radps=command.commanded_joint_speed_radps,
            gripper_closed_cmd=command.gripper > 0.0,
            tcp_moved_m=command.tcp_moved_m,
            contacts=contacts,
            tcp_speed_mps=max(speed_before, self.state.tcp_speed_mps),
            diverged=diverged,
            human=None if self.state.human is None else self._human_state(contacts),
        )

    # ------------------------------------------------------------------ a robot elsewhere
    def mirror(self, measured: MeasuredState) -> ContactSummary:
        """Put the robot and the objects where a real robot's sensors say they are, for a
        controller that runs this task's observation and safety layer beside a robot it does
        not simulate: joint and object states in, kinematics and contacts computed
        (``mj_forward``), no physics step. Returns what the robot touches there."""
        model, data, index = self.model, self.data, self.index
        data.qpos[index.arm_qpos_adr] = measured.arm_qpos
        data.qvel[index.arm_dof_adr] = measured.arm_qvel
        data.qpos[self._finger_qpos_adr] = measured.finger_qpos
        data.qvel[self._finger_dof_adr] = measured.finger_qvel
        cube, dof = index.cube_qpos_adr, index.cube_dof_adr
        data.qpos[cube : cube + 3] = measured.cube_pos_m
        data.qpos[cube + 3 : cube + 7] = measured.cube_quat
        data.qvel[dof : dof + 3] = measured.cube_vel_mps
        data.qvel[dof + 3 : dof + 6] = 0.0
        if index.obstacle_body >= 0:
            if measured.obstacle_pos_m is None:
                raise ValueError(f"{self.spec.name} has a bar: its measured position is needed")
            model.body_pos[index.obstacle_body] = measured.obstacle_pos_m
        if index.human_mocap >= 0:
            if measured.hand_pos_m is None or measured.hand_quat is None:
                raise ValueError(f"{self.spec.name} has a person: the hand's pose is needed")
            data.mocap_pos[index.human_mocap] = measured.hand_pos_m
            data.mocap_quat[index.human_mocap] = measured.hand_quat
            self.state.hand = (
                np.asarray(measured.hand_pos_m, dtype=float).tolist(),
                np.asarray(measured.hand_vel_mps, dtype=float).tolist(),
            )
        mujoco.mj_forward(model, data)
        self._update_tcp_velocity()
        return self._summarize_contacts(data)

    def start_from(self, measured: MeasuredState) -> None:
        """Begin an episode where the measured robot is: the joint reference at its joint
        angles, the TCP reference at its TCP, the gripper commanded open, no queued command."""
        self.state = EpisodeState(
            q_ref=np.array(measured.arm_qpos, dtype=float),
            pending=deque(HOLD_STILL.copy() for _ in range(self._latency)),
        )
        self.mirror(measured)
        self.state.tcp_ref_m = self.tcp_pos_m.tolist()
        self._ctrl[self._gripper_ctrl] = self._gripper_open

    def measure(self) -> MeasuredState:
        """What a robot's sensors would report now (the stand-in robot's side of ``mirror``):
        joint angles and speeds, the cube's pose and velocity, the bar's position."""
        data, index = self.data, self.index
        cube, dof = index.cube_qpos_adr, index.cube_dof_adr
        return MeasuredState(
            arm_qpos=data.qpos[index.arm_qpos_adr].copy(),
            arm_qvel=data.qvel[index.arm_dof_adr].copy(),
            finger_qpos=data.qpos[self._finger_qpos_adr].copy(),
            finger_qvel=data.qvel[self._finger_dof_adr].copy(),
            cube_pos_m=data.qpos[cube : cube + 3].copy(),
            cube_quat=data.qpos[cube + 3 : cube + 7].copy(),
            cube_vel_mps=data.qvel[dof : dof + 3].copy(),
            obstacle_pos_m=None
            if self.obstacle_pos_m is None
            else np.array(self.obstacle_pos_m, dtype=float),
            **self._measured_hand(),
        )

    def _measured_hand(self) -> dict[str, np.ndarray | None]:
        """The person's hand as a tracker would report it (tasks with a person)."""
        mocap = self.index.human_mocap
        if mocap < 0 or self.state.hand is None:
            return {}
        return {
            "hand_pos_m": self.data.mocap_pos[mocap].copy(),
            "hand_quat": self.data.mocap_quat[mocap].copy(),
            "hand_vel_mps": np.array(self.state.hand[1], dtype=float),
        }

    # --------------------------------------------------------------------- human proxy
    def human_hand_state(self) -> tuple[Sequence[float], Sequence[float]]:
        """The proxy's hand centre (m) and velocity (m/s) now, world frame, as Python floats
        (computed once per reset and step)."""
        if self.state.hand is None:
            raise RuntimeError(f"{self.spec.name} has no human proxy")
        return self.state.hand

    def _step_with_human(self) -> None:
        """The physics step in chunks, moving the proxy to its pose at the end of each."""
        assert self.state.human is not None and self._mocap_pos is not None
        model, data, human = self.model, self.data, self.state.human
        n_substeps, chunk, step_s = self.n_substeps, self._human_chunk, self._physics_dt
        start, mocap_pos = self.state.time_s, self._mocap_pos
        if human.still_between(start + (chunk or n_substeps) * step_s, start + n_substeps * step_s):
            # At rest for the whole step: every chunk would set the same position, and one
            # mj_step over all substeps is the chunks' physics exactly.
            mocap_pos[:] = human.position(start + n_substeps * step_s)
            mujoco.mj_step(model, data, nstep=n_substeps)
            return
        for end, n in self._chunks:
            mocap_pos[:] = human.position(start + end * step_s)
            mujoco.mj_step(model, data, nstep=n)

    def _human_state(self, contacts: ContactSummary) -> HumanState:
        assert self.state.human is not None and self._ssm is not None
        assert self.separation_query is not None
        hand_pos, hand_vel = self.state.hand = self.state.human.motion(self.state.time_s)
        separation, approach = self.separation_and_approach()
        dt = self._dt
        for i, touching in enumerate((contacts.human_hand, contacts.human_forearm)):
            self.state.contact_steps[i] = self.state.contact_steps[i] + 1 if touching else 0
        return HumanState(
            separation_m=separation,
            robot_speed_mps=self.state.tcp_speed_mps,
            human_speed_mps=approach,
            hand_pos_m=hand_pos,
            hand_vel_mps=hand_vel,
            hand_contact_s=self.state.contact_steps[0] * dt,
            forearm_contact_s=self.state.contact_steps[1] * dt,
        )

    def separation_and_approach(self) -> tuple[float, float]:
        """The robot-person separation now (m, capped at ``separation_cap_m``, 0 when
        touching) and the hand's speed toward the robot (m/s, >= 0): its velocity along the
        direction from the person's closest point to the robot's (from the hand to the TCP
        beyond the cap or in contact)."""
        assert self.separation_query is not None and self.state.hand is not None
        best, direction = self.separation_query(self.model, self.data)
        hand_pos, hand_vel = self.state.hand
        if direction is None or best <= 0.0:  # beyond the cap, or touching
            direction = np.subtract(hand_pos, self.tcp_pos_m)
        direction = np.asarray(direction)
        unit = direction / max(mujoco.mju_norm3(direction), 1e-9)
        approach = -float(np.dot(hand_vel, unit))
        return max(float(best), 0.0), max(0.0, approach)

    def _update_tcp_velocity(self) -> None:
        """The TCP site's velocity in world orientation (``mj_objectVelocity``: angular in
        rad/s, then linear in m/s) and its linear speed (m/s)."""
        mujoco.mj_objectVelocity(
            self.model, self.data, mujoco.mjtObj.mjOBJ_SITE, self.index.tcp_site, self._tcp_vel, 0
        )
        self.state.tcp_vel = self._tcp_vel.tolist()
        self.state.tcp_speed_mps = mujoco.mju_norm3(self._tcp_vel[3:])

    def _diverged(self) -> bool:
        """MuJoCo checks qpos, qvel and qacc for NaN/Inf/huge values every step and resets the
        state itself when one is bad, raising a warning counter; we notice and report it."""
        count = self._divergence_count()
        if count != self._bad_state_count:
            self._bad_state_count = count
            return True
        return False

    def _divergence_count(self) -> int:
        return sum(self._divergence_counts.tolist())

    # ------------------------------------------------------------------------ accessors
    # Views into MuJoCo's arrays, made once (read-only use; copy before keeping them).
    def _bind_views(self) -> None:
        model, data, index = self.model, self.data, self.index
        self._ctrl = data.ctrl
        self._arm_ctrl = as_index(index.arm_actuators)
        self._gripper_ctrl = as_index(index.gripper_actuators)
        self._divergence_counts = data.warning.number[_DIVERGENCE_WARNINGS]
        mocap = index.human_mocap
        self._mocap_pos: np.ndarray | None = data.mocap_pos[mocap] if mocap >= 0 else None
        self._physics_dt = float(model.opt.timestep)
        self._human_chunk = chunk = self.n_substeps // HUMAN_UPDATES_PER_STEP
        ends = [*(range(chunk, self.n_substeps, chunk) if chunk else ()), self.n_substeps]
        self._chunks = [(end, end - begin) for begin, end in zip([0, *ends], ends, strict=False)]
        """The proxy's moves within a step: (substeps done at the chunk's end, its length)."""
        self.tcp_pos_m: np.ndarray = data.site_xpos[index.tcp_site]
        self._tcp_vel = np.zeros(6)
        self.cube_pos_m: np.ndarray = data.xpos[index.cube_body]
        self.pad_left_pos_m: np.ndarray = data.geom_xpos[index.pad_geoms[0]]
        self.pad_right_pos_m: np.ndarray = data.geom_xpos[index.pad_geoms[1]]
        dof = index.cube_dof_adr
        self.cube_vel_mps: np.ndarray = data.qvel[dof : dof + 3]
        self.obstacle_pos_m: np.ndarray | None = (
            model.body_pos[index.obstacle_body] if index.obstacle_body >= 0 else None
        )
        arm_qpos = as_index(index.arm_qpos_adr)
        if not isinstance(arm_qpos, slice):
            raise RuntimeError("arm joints must have contiguous qpos addresses")
        self.arm_qpos: np.ndarray = data.qpos[arm_qpos]
        fingers = model.actuator_trnid[index.gripper_actuators, 0]
        self._finger_qpos_adr = model.jnt_qposadr[fingers]
        self._finger_dof_adr = model.jnt_dofadr[fingers]

    @property
    def q_ref(self) -> np.ndarray:
        """The safety layer's arm joint reference (rad): what the servos are commanded."""
        return self.state.q_ref

    @property
    def tcp_vel_mps(self) -> list[float]:
        """The TCP's linear velocity (m/s, world frame) at the end of the step, Python floats."""
        return self.state.tcp_vel[3:]

    @property
    def tcp_ref_m(self) -> np.ndarray:
        """The TCP reference (m, world): where the safety layer last commanded the TCP."""
        return np.array(self.state.tcp_ref_m)

    @property
    def gripper_closure(self) -> float:
        """Commanded closure, 0 = open .. 1 = closed (the ramped gripper target)."""
        return self.state.gripper_closure_cmd
