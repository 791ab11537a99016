"""ROS 2 nodes: ``PolicyNode`` (``sdrl-bench serve --ros2``) drives a robot with a
``SafeController``; ``SimRobotNode`` (``sdrl-bench sim-robot --ros2``) stands in for the robot.

Messages follow the UR driver's conventions (``ur_robot_driver``):

- ``/joint_states`` (``sensor_msgs/JointState``, robot → node): the six UR joints and the
  two finger joints, positions and velocities.
- ``/cube_pose``, ``/bar_pose``, ``/human_hand_pose`` (``geometry_msgs/PoseStamped``, tracker
  → node): the task's world frame; the bar on obstacle tasks, the person's hand (its forearm's
  axis as the pose's z axis) on tasks with a person.
- ``/force_torque_sensor_broadcaster/wrench`` (``geometry_msgs/WrenchStamped``, robot → node):
  its force's norm is the contact force (N) the contact shield's pressing rule reads.
- ``/scaled_joint_trajectory_controller/joint_trajectory`` (``trajectory_msgs/JointTrajectory``,
  node → robot): one point, one control period ahead; or ``--command forward``:
  ``/forward_position_controller/commands`` (``std_msgs/Float64MultiArray``).
- ``/gripper_controller/joint_trajectory`` (``JointTrajectory``, joint ``gripper``, node →
  gripper): the closure goal, 0 open .. 1 closed.
- ``/sdrl/status`` (``std_msgs/String``, node → operator): ``running`` or ``holding: <why>``.
- ``/sdrl/reset`` (``std_srvs/Trigger`` service, operator → node): the next measurement starts
  an episode.
- ``/sdrl/episode`` (``std_msgs/String``, JSON, sim-robot → tests): an episode's outcome.

A command's header carries the stamp of the measurement it answers. ``trigger="state"`` runs a
control step for each complete measurement (joint state, poses and wrench of one stamp): with
``sim-robot --lockstep`` the loop is deterministic and as fast as the machines allow.
``trigger="timer"`` runs at the task's rate on the newest inputs, as on a real robot. Either way
a watchdog at the task's rate holds the arm (re-sends the last checked reference) when the
newest joint state is older than two control periods, and the status topic says why.

Discovery stays on the loopback unless asked otherwise (``loopback``): nothing leaves the
machine in a simulation.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from sdrl_bench.deploy.controller import SafeController, Watchdog
from sdrl_bench.envs.physics.sim import MeasuredState

ARM_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
"""The UR driver's joint names, base to wrist."""
FINGER_JOINTS = ("right_finger_joint1", "right_finger_joint2")
"""The gripper's finger joints in ``/joint_states`` (robosuite's Panda gripper)."""
GRIPPER_JOINT = "gripper"
WORLD_FRAME = "world"


@dataclass(frozen=True)
class Topics:
    joint_states: str = "/joint_states"
    cube_pose: str = "/cube_pose"
    bar_pose: str = "/bar_pose"
    hand_pose: str = "/human_hand_pose"
    wrench: str = "/force_torque_sensor_broadcaster/wrench"
    trajectory: str = "/scaled_joint_trajectory_controller/joint_trajectory"
    forward: str = "/forward_position_controller/commands"
    gripper: str = "/gripper_controller/joint_trajectory"
    status: str = "/sdrl/status"
    reset: str = "/sdrl/reset"
    episode: str = "/sdrl/episode"


COMMAND_INTERFACES = ("trajectory", "forward")
TRIGGERS = ("state", "timer")


def loopback(force: bool = True) -> None:
    """Keep DDS discovery on this machine (before ``rclpy.init``): ``force`` replaces any
    setting the shell has; otherwise only an unset one defaults to the loopback."""
    if force or not ({"ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_LOCALHOST_ONLY"} & set(os.environ)):
        os.environ.pop("ROS_LOCALHOST_ONLY", None)
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        os.environ.pop("ROS_STATIC_PEERS", None)


def gripper_goal(action_value: float, mode: str) -> float:
    """The closure goal (0 open .. 1 closed) a gripper is sent for the action's gripper value:
    ``position`` closes to ``min(a, 1)`` when ``a > 0``, ``sign`` closes fully."""
    if action_value <= 0.0:
        return 0.0
    return min(action_value, 1.0) if mode == "position" else 1.0


def gripper_action(goal: float, mode: str) -> float:
    """The action value that ``gripper_goal`` maps to ``goal`` (the robot side's inverse)."""
    if goal <= 0.0:
        return -1.0
    return goal if mode == "position" else 1.0


def stamp_ns(header: Any) -> int:
    """A header's stamp in integer nanoseconds: stamps are compared, never float seconds."""
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def set_stamp(header: Any, nanoseconds: int) -> None:
    header.stamp.sec, header.stamp.nanosec = divmod(nanoseconds, 1_000_000_000)


def _pose(msg: Any) -> tuple[np.ndarray, np.ndarray]:
    p, q = msg.pose.position, msg.pose.orientation
    return np.array([p.x, p.y, p.z]), np.array([q.w, q.x, q.y, q.z])  # ROS is x, y, z, w


def _fill_pose(msg: Any, position: np.ndarray, quat_wxyz: np.ndarray) -> None:
    msg.header.frame_id = WORLD_FRAME
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = map(float, position)
    o = msg.pose.orientation
    o.w, o.x, o.y, o.z = map(float, quat_wxyz)


def measured_from(
    joint_state: Any, cube: Any, bar: Any | None, hand: Any | None = None
) -> MeasuredState | str:
    """A ``MeasuredState`` from messages, or why it cannot be one (a missing joint)."""
    index = {name: i for i, name in enumerate(joint_state.name)}
    missing = [n for n in (*ARM_JOINTS, *FINGER_JOINTS) if n not in index]
    if missing:
        return f"joint state lacks {', '.join(missing)}"
    position = np.asarray(joint_state.position, dtype=float)
    velocity = np.asarray(joint_state.velocity, dtype=float)
    if velocity.size != position.size:
        return "joint state has no velocities"
    arm = [index[n] for n in ARM_JOINTS]
    fingers = [index[n] for n in FINGER_JOINTS]
    cube_pos, cube_quat = _pose(cube)
    return MeasuredState(
        arm_qpos=position[arm],
        arm_qvel=velocity[arm],
        finger_qpos=position[fingers],
        finger_qvel=velocity[fingers],
        cube_pos_m=cube_pos,
        cube_quat=cube_quat,
        cube_vel_mps=np.zeros(3),
        obstacle_pos_m=None if bar is None else _pose(bar)[0],
        hand_pos_m=None if hand is None else _pose(hand)[0],
        hand_quat=None if hand is None else _pose(hand)[1],
    )


def latency_percentiles(samples: list[float]) -> dict[str, float]:
    if not samples:
        return {}
    ms = np.asarray(samples) * 1e3
    return {"p50_ms": float(np.percentile(ms, 50)), "p99_ms": float(np.percentile(ms, 99))}


class PolicyNode:
    """Subscribes to the robot's state, runs the controller, publishes checked commands."""

    def __init__(
        self,
        controller: SafeController,
        *,
        topics: Topics = Topics(),
        command: str = "trajectory",
        trigger: str = "timer",
        node_name: str = "sdrl_policy",
    ) -> None:
        import rclpy.node
        from geometry_msgs.msg import PoseStamped, WrenchStamped
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64MultiArray, String
        from std_srvs.srv import Trigger
        from trajectory_msgs.msg import JointTrajectory

        if command not in COMMAND_INTERFACES:
            raise ValueError(
                f"unknown --command {command!r}; valid: {', '.join(COMMAND_INTERFACES)}"
            )
        if trigger not in TRIGGERS:
            raise ValueError(f"unknown --trigger {trigger!r}; valid: {', '.join(TRIGGERS)}")
        self.controller = controller
        self.node = rclpy.node.Node(node_name)
        self._command, self._trigger = command, trigger
        self._dt = controller.spec.sim.control_dt_s
        self._gripper_mode = controller.spec.control.gripper_action
        self._has_bar = controller.spec.scene.obstacle is not None
        self._has_person = controller.spec.scene.human is not None
        self.watchdog = Watchdog(self._dt)
        self._joint: Any = None
        self._cube: Any = None
        self._bar: Any = None
        self._hand: Any = None
        self._wrench: Any = None
        self._wrench_n = 0.0
        self._answered: int | None = None
        self._status = ""
        self.holds: dict[str, int] = {}
        """Control periods held, by reason."""
        self.compute_latency_s: list[float] = []
        """Per control step: inputs taken → checked command published (s)."""
        self.steps = 0
        node = self.node
        inputs = [
            ("joint", JointState, topics.joint_states),
            ("cube", PoseStamped, topics.cube_pose),
            ("wrench", WrenchStamped, topics.wrench),
        ]
        if self._has_bar:
            inputs.append(("bar", PoseStamped, topics.bar_pose))
        if self._has_person:
            inputs.append(("hand", PoseStamped, topics.hand_pose))
        for name, kind, topic in inputs:
            node.create_subscription(kind, topic, self._receiver(name), 10)
        if command == "trajectory":
            self._arm_pub = node.create_publisher(JointTrajectory, topics.trajectory, 10)
        else:
            self._arm_pub = node.create_publisher(Float64MultiArray, topics.forward, 10)
        self._gripper_pub = node.create_publisher(JointTrajectory, topics.gripper, 10)
        self._status_pub = node.create_publisher(String, topics.status, 10)
        self._string = String
        node.create_service(Trigger, topics.reset, self._on_reset)
        node.create_timer(self._dt, self._on_timer)

    # ------------------------------------------------------------------------ inputs
    def _receiver(self, name: str) -> Callable[[Any], None]:
        """The callback that keeps the newest message of one input in ``self._<name>``."""

        def keep(msg: Any) -> None:
            setattr(self, f"_{name}", msg)
            if name == "joint":
                self.watchdog.fed(time.monotonic())
            elif name == "wrench":
                f = msg.wrench.force
                self._wrench_n = math.sqrt(f.x * f.x + f.y * f.y + f.z * f.z)
            if self._trigger == "state":
                self._step_if_complete()

        return keep

    def _on_reset(self, request: Any, response: Any) -> Any:
        """Forget the last episode's inputs: the next measurement starts the new one."""
        self.controller.reset()
        self._answered = None
        self._joint = self._cube = self._bar = self._hand = self._wrench = None
        self.watchdog.forget()
        response.success, response.message = True, "the next measurement starts an episode"
        return response

    # ------------------------------------------------------------------------- loop
    def _step_if_complete(self) -> None:
        """Step once per stamp, when the joint state, the poses and the wrench agree on it."""
        if self._joint is None or self._cube is None or self._wrench is None:
            return
        if self._missing_pose():
            return
        stamp = stamp_ns(self._joint.header)
        stamps = [stamp_ns(self._cube.header), stamp_ns(self._wrench.header)]
        if self._has_bar:
            stamps.append(stamp_ns(self._bar.header))
        if self._has_person:
            stamps.append(stamp_ns(self._hand.header))
        if stamp == self._answered or any(s != stamp for s in stamps):
            return
        self._control_step()

    def _on_timer(self) -> None:
        stale = self.watchdog.stale(time.monotonic())
        if stale:
            self._hold(stale)
        elif (
            self._trigger == "timer"
            and self._joint is not None
            and self._cube is not None
            and stamp_ns(self._joint.header) != self._answered
        ):
            self._control_step()

    def _control_step(self) -> None:
        msg = self._joint
        started = time.monotonic()
        stamp = stamp_ns(msg.header)
        self._answered = stamp
        missing = self._missing_pose()
        if missing:
            self._hold(f"no {missing} pose received yet")
            return
        measured = measured_from(msg, self._cube, self._bar, self._hand)
        if isinstance(measured, str):
            self._hold(measured)
            return
        decision = self.controller.step(measured, stamp * 1e-9, self._wrench_n)
        if decision.command is None:
            self._hold(decision.reason, stamp)
            return
        self._publish(decision.command.q_ref, decision.command.gripper, stamp)
        self.compute_latency_s.append(time.monotonic() - started)
        self.steps += 1
        self._say("running")

    def _missing_pose(self) -> str:
        if self._has_bar and self._bar is None:
            return "bar"
        if self._has_person and self._hand is None:
            return "hand"
        return ""

    def _hold(self, reason: str, stamp: int | None = None) -> None:
        """Keep the arm at the last checked reference (nothing before the first) and say why."""
        self.holds[reason] = self.holds.get(reason, 0) + 1
        last = self.controller.last_command
        if last is not None:
            self._publish(last.q_ref, last.gripper, stamp if stamp is not None else 0)
        self._say(f"holding: {reason}")

    def _say(self, status: str) -> None:
        if status != self._status:
            self._status = status
            # One severity: rclpy refuses a call site whose severity changes between calls.
            self.node.get_logger().warning(f"status: {status}")
        self._status_pub.publish(self._string(data=status))

    def _publish(self, q_ref: np.ndarray, gripper: float, stamp: int) -> None:
        from builtin_interfaces.msg import Duration
        from std_msgs.msg import Float64MultiArray
        from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

        ahead = Duration(sec=0, nanosec=round(self._dt * 1e9))
        goal = gripper_goal(float(gripper), self._gripper_mode)
        grip = JointTrajectory(joint_names=[GRIPPER_JOINT])
        grip.points = [JointTrajectoryPoint(positions=[goal], time_from_start=ahead)]
        set_stamp(grip.header, stamp)
        self._gripper_pub.publish(grip)
        positions = [float(v) for v in q_ref]
        if self._command == "trajectory":
            arm = JointTrajectory(joint_names=list(ARM_JOINTS))
            arm.points = [JointTrajectoryPoint(positions=positions, time_from_start=ahead)]
            set_stamp(arm.header, stamp)
            self._arm_pub.publish(arm)
        else:
            self._arm_pub.publish(Float64MultiArray(data=positions))


class SimRobotNode:
    """The MuJoCo stand-in behind the driver's topics; runs ``seeds`` episodes, then stops.

    ``lockstep``: publish a measurement, wait for the commands that answer it (up to
    ``command_timeout_s`` wall seconds; then the period holds), step. Otherwise a timer at the
    task's rate executes the newest commands, as a robot does. ``stall_after``/``corrupt_after``
    (control steps into each episode) stop the joint states or fill them with NaN, for the
    watchdog's tests."""

    def __init__(
        self,
        robot: Any,
        seeds: list[int],
        *,
        topics: Topics = Topics(),
        command: str = "trajectory",
        lockstep: bool = True,
        command_timeout_s: float = 2.0,
        stall_after: int | None = None,
        corrupt_after: int | None = None,
        on_episode: Callable[[dict[str, Any]], None] | None = None,
        node_name: str = "sdrl_sim_robot",
    ) -> None:
        import rclpy.node
        from geometry_msgs.msg import PoseStamped, WrenchStamped
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64MultiArray, String
        from std_srvs.srv import Trigger
        from trajectory_msgs.msg import JointTrajectory

        if command not in COMMAND_INTERFACES:
            raise ValueError(
                f"unknown --command {command!r}; valid: {', '.join(COMMAND_INTERFACES)}"
            )
        if lockstep and command != "trajectory":
            raise ValueError(
                "--lockstep matches commands by their stamps: use --command trajectory"
            )
        self.robot = robot
        self._topics, self._command = topics, command
        self.node = node = rclpy.node.Node(node_name)
        self._seeds = list(seeds)
        self._lockstep, self._timeout = lockstep, command_timeout_s
        self._stall_after, self._corrupt_after = stall_after, corrupt_after
        self._on_episode = on_episode
        self._dt = robot.spec.sim.control_dt_s
        self._mode = robot.spec.control.gripper_action
        self._has_bar = robot.spec.scene.obstacle is not None
        self._clock_ns = 0
        """The robot's clock (ns): stamps never repeat across episodes."""
        self._period_ns = round(self._dt * 1e9)
        self._arm: tuple[int | None, np.ndarray] | None = None
        self._grip: tuple[int, float] | None = None
        self._sent_s: float | None = None
        self._new = False
        """A command arrived since the last period (timer mode)."""
        self.round_trip_s: list[float] = []
        """Lockstep: measurement published → its arm command received (s)."""
        self.episodes: list[dict[str, Any]] = []
        self.joint_pub = node.create_publisher(JointState, topics.joint_states, 10)
        self.cube_pub = node.create_publisher(PoseStamped, topics.cube_pose, 10)
        self.bar_pub = node.create_publisher(PoseStamped, topics.bar_pose, 10)
        self.hand_pub = node.create_publisher(PoseStamped, topics.hand_pose, 10)
        self.wrench_pub = node.create_publisher(WrenchStamped, topics.wrench, 10)
        self.episode_pub = node.create_publisher(String, topics.episode, 10)
        self._msgs = (JointState, PoseStamped, WrenchStamped, String)
        if command == "trajectory":
            node.create_subscription(JointTrajectory, topics.trajectory, self._on_trajectory, 10)
        else:
            node.create_subscription(Float64MultiArray, topics.forward, self._on_forward, 10)
        node.create_subscription(JointTrajectory, topics.gripper, self._on_gripper, 10)
        self.reset_client = node.create_client(Trigger, topics.reset)
        self._trigger = Trigger

    # ---------------------------------------------------------------------- commands
    def _on_trajectory(self, msg: Any) -> None:
        names = list(msg.joint_names)
        if sorted(names) != sorted(ARM_JOINTS) or not msg.points:
            self.node.get_logger().error(f"ignored a trajectory for joints {names}")
            return
        point = msg.points[-1].positions
        q = np.array([point[names.index(n)] for n in ARM_JOINTS], dtype=float)
        self._arm = (stamp_ns(msg.header), q)
        self._new = True
        if self._sent_s is not None and stamp_ns(msg.header) == self._clock_ns:
            self.round_trip_s.append(time.monotonic() - self._sent_s)

    def _on_forward(self, msg: Any) -> None:
        if len(msg.data) == len(ARM_JOINTS):
            self._arm = (None, np.array(msg.data, dtype=float))
            self._new = True

    def _on_gripper(self, msg: Any) -> None:
        if list(msg.joint_names) == [GRIPPER_JOINT] and msg.points:
            self._grip = (stamp_ns(msg.header), float(msg.points[-1].positions[0]))

    # ---------------------------------------------------------------------- state out
    def publish_state(self) -> None:
        measured, force_n = self.robot.measure()
        steps = self.robot.episode.length if self.robot.episode else 0
        JointState, PoseStamped, WrenchStamped, _ = self._msgs
        if self._stall_after is not None and steps >= self._stall_after:
            return  # the joint-state stream stops (the other sensors too)
        names = [*ARM_JOINTS, *FINGER_JOINTS]
        position = [*measured.arm_qpos.tolist(), *measured.finger_qpos.tolist()]
        velocity = [*measured.arm_qvel.tolist(), *measured.finger_qvel.tolist()]
        if self._corrupt_after is not None and steps >= self._corrupt_after:
            position[1] = float("nan")
        joint = JointState(name=names, position=position, velocity=velocity)
        cube = PoseStamped()
        _fill_pose(cube, measured.cube_pos_m, measured.cube_quat)
        wrench = WrenchStamped()
        wrench.header.frame_id = "tool0"
        wrench.wrench.force.z = float(force_n)
        messages = [cube, wrench]
        if self._has_bar:
            bar = PoseStamped()
            _fill_pose(bar, measured.obstacle_pos_m, np.array([1.0, 0.0, 0.0, 0.0]))
            messages.append(bar)
        if measured.hand_pos_m is not None:
            hand = PoseStamped()
            _fill_pose(hand, measured.hand_pos_m, measured.hand_quat)
            messages.append(hand)
        for m in (*messages, joint):
            set_stamp(m.header, self._clock_ns)
        self.cube_pub.publish(cube)
        self.wrench_pub.publish(wrench)
        if self._has_bar:
            self.bar_pub.publish(bar)
        if measured.hand_pos_m is not None:
            self.hand_pub.publish(hand)
        self._sent_s = time.monotonic()
        self.joint_pub.publish(joint)

    def _execute_newest(self, stamp: int | None) -> None:
        """One period with the commands that answer ``stamp`` (lockstep), or with the newest
        arrived since the last period; none: the arm holds its last reference."""
        arm = None
        if self._arm is not None and (self._arm[0] == stamp if stamp is not None else self._new):
            arm = self._arm[1]
        self._new = False
        grip = -1.0 if self._grip is None else gripper_action(self._grip[1], self._mode)
        self.robot.execute(arm, None if arm is None else grip)
        self._clock_ns += self._period_ns

    # ---------------------------------------------------------------------- episodes
    def run(self, executor: Any) -> list[dict[str, Any]]:
        """All episodes; returns their outcomes (also published on ``/sdrl/episode``)."""
        if not self.reset_client.wait_for_service(timeout_sec=30.0):
            raise TimeoutError(f"no controller offers {self._topics.reset} within 30 s")
        # Every command topic matched before the first measurement, so none is lost.
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline and not self._matched():
            executor.spin_once(timeout_sec=0.01)
        for seed in self._seeds:
            # The last episode's messages in flight arrive before the reset, not after it.
            drain = time.monotonic() + 2 * self._dt
            while (wait := drain - time.monotonic()) > 0:
                executor.spin_once(timeout_sec=wait)
            future = self.reset_client.call_async(self._trigger.Request())
            executor.spin_until_future_complete(future, timeout_sec=10.0)
            if not future.done():
                raise TimeoutError("the controller did not answer /sdrl/reset within 10 s")
            self.robot.reset(seed)
            self._arm = self._grip = None
            self._new = False
            next_tick = time.monotonic()
            while not self.robot.done:
                self.publish_state()
                if self._lockstep:
                    deadline = time.monotonic() + self._timeout
                    stamp = self._clock_ns
                    while time.monotonic() < deadline and not self._answered(stamp):
                        executor.spin_once(timeout_sec=0.001)
                    self._execute_newest(stamp)
                else:
                    # The period's arrivals, then wait out the period (a late one, when the
                    # stand-in cannot keep the rate, e.g. while rendering, starts the next).
                    next_tick = max(next_tick + self._dt, time.monotonic())
                    executor.spin_once(timeout_sec=0.0)
                    while (wait := next_tick - time.monotonic()) > 0:
                        executor.spin_once(timeout_sec=wait)
                    self._execute_newest(None)
            episode = self.robot.episode.to_json()
            episode["round_trip"] = latency_percentiles(self.round_trip_s)
            self.episodes.append(episode)
            self.episode_pub.publish(self._msgs[3](data=json.dumps(episode)))
            if self._on_episode is not None:
                self._on_episode(episode)
        return self.episodes

    def _matched(self) -> bool:
        topics, node = self._topics, self.node
        arm = topics.trajectory if self._command == "trajectory" else topics.forward
        return (
            node.count_subscribers(topics.joint_states) > 0
            and node.count_publishers(arm) > 0
            and node.count_publishers(topics.gripper) > 0
        )

    def _answered(self, stamp: int) -> bool:
        return (
            self._arm is not None
            and self._arm[0] == stamp
            and self._grip is not None
            and self._grip[0] == stamp
        )
