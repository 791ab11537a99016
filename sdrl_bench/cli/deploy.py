"""``sdrl-bench serve`` (a policy driving a robot over ROS 2) and ``sdrl-bench sim-robot`` (the
MuJoCo stand-in for the robot): the loop of ``sdrl_bench.deploy``."""

from __future__ import annotations

import argparse
import signal
from pathlib import Path
from typing import Any

from sdrl_bench.cli.commands import help_for
from sdrl_bench.cli.console import console

ROS_HINT = "pip install 'sdrl-bench[ros]' (ROS 2 Jazzy's Python wheels)"


def add_parsers(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    from sdrl_bench.deploy.ros2 import COMMAND_INTERFACES, TRIGGERS

    s = sub.add_parser(
        "serve",
        help=help_for("serve"),
        description="Drive a robot with an exported policy: subscribe to its joint states, the "
        "object poses and the wrist wrench, build the task's observation with the env's code, "
        "run the policy at the task's rate behind its shields and the task's safety layer "
        "(workspace, IK, joint-speed limit), and publish checked joint commands; a watchdog "
        "holds the arm on a stale, non-finite or out-of-range input. Runs until Ctrl-C. "
        "Discovery stays on the loopback unless --discovery subnet.",
    )
    s.add_argument("policy", help="an exported POLICY.onnx (with its sidecar), or 'scripted'")
    s.add_argument("--ros2", action="store_true", help="talk ROS 2 (the one middleware so far)")
    s.add_argument("--task", help="the task, for 'scripted' (an ONNX policy's sidecar names it)")
    s.add_argument(
        "--shield",
        help="comma-separated shields replacing the ones the policy trained behind; 'none' for "
        "none (default: as trained)",
    )
    s.add_argument(
        "--command",
        choices=COMMAND_INTERFACES,
        default="trajectory",
        help="scaled joint trajectory controller or forward position controller",
    )
    s.add_argument(
        "--trigger",
        choices=TRIGGERS,
        default="timer",
        help="a control step per task period (timer) or per measurement (state, "
        "with sim-robot --lockstep)",
    )
    s.add_argument(
        "--discovery",
        choices=("localhost", "subnet"),
        default="localhost",
        help="DDS discovery range: subnet only for a driver on another machine",
    )
    s.add_argument("--stats", metavar="JSON", help="write step count and latency here on exit")
    s.set_defaults(func=cmd_serve)

    r = sub.add_parser(
        "sim-robot",
        help=help_for("sim-robot"),
        description="A MuJoCo stand-in for the robot driver: publishes joint states, object "
        "poses and the wrist wrench, executes joint commands through the task's physics, and "
        "scores each episode as the evaluation does. Discovery is always on the loopback.",
    )
    r.add_argument("--ros2", action="store_true", help="talk ROS 2 (the one middleware so far)")
    r.add_argument("--task", default="grasp", help="task name or Gymnasium id")
    r.add_argument("--seed", type=int, default=0, help="first episode's seed")
    r.add_argument("--episodes", type=int, default=1, help="episodes, on seeds seed, seed+1, ...")
    r.add_argument(
        "--command",
        choices=COMMAND_INTERFACES,
        default="trajectory",
        help="which controller's topic to execute",
    )
    r.add_argument(
        "--lockstep",
        action="store_true",
        help="wait for the command answering each measurement (deterministic, fast)",
    )
    r.add_argument("--video", metavar="PATH", help="render the episodes to .mp4 or .gif")
    r.add_argument("--out", metavar="JSON", help="write the episodes' outcomes and latencies")
    r.add_argument(
        "--stall-after",
        type=int,
        metavar="N",
        help="[test] stop publishing after N steps of each episode",
    )
    r.add_argument(
        "--corrupt-after",
        type=int,
        metavar="N",
        help="[test] publish NaN joint angles after N steps of each episode",
    )
    r.set_defaults(func=cmd_sim_robot)


def _rclpy() -> Any:
    try:
        import rclpy
    except ImportError as err:
        raise ValueError(f"ROS 2 is not installed ({err}): {ROS_HINT}") from None
    return rclpy


def _need_ros2(args: argparse.Namespace, command: str) -> None:
    if not args.ros2:
        raise ValueError(f"{command} needs a middleware: add --ros2")


def _write(path: str | None, document: dict[str, Any]) -> None:
    if path:
        from sdrl_bench.config.files import atomic_write_json

        atomic_write_json(Path(path), document)


def _check_out(path: str | None) -> None:
    if path and not Path(path).parent.is_dir():
        raise ValueError(f"{path}: folder {Path(path).parent} does not exist")


def cmd_serve(args: argparse.Namespace) -> None:
    from sdrl_bench.config.baseline import parse_shields
    from sdrl_bench.deploy.controller import SafeController
    from sdrl_bench.deploy.ros2 import PolicyNode, latency_percentiles, loopback

    _need_ros2(args, "serve")
    _check_out(args.stats)
    shields = None
    if args.shield is not None:
        shields = () if args.shield == "none" else parse_shields(args.shield)
    if args.policy == "scripted":
        if not args.task:
            raise ValueError("serve scripted: name the task with --task")
        controller = SafeController.scripted(args.task, shields=shields or ())
    else:
        if not Path(args.policy).is_file():
            raise FileNotFoundError(f"{args.policy}: no such policy file")
        if args.task:
            raise ValueError("--task is for 'scripted': an ONNX policy's sidecar names its task")
        controller = SafeController.from_onnx(args.policy, shields=shields)
    loopback(force=args.discovery == "localhost")
    rclpy = _rclpy()
    from rclpy.signals import SignalHandlerOptions

    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    # Ctrl-C and SIGTERM (a service manager's stop) end the loop the same way, with the stats
    # written; also where the shell started the node with SIGINT ignored.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    node = PolicyNode(controller, command=args.command, trigger=args.trigger)
    layers = ", ".join(type(s).__name__ for s in controller.shields) or "none"
    console.print(
        f"serving {controller.name} on {controller.spec.name} at "
        f"{1 / controller.spec.sim.control_dt_s:g} Hz; shields: {layers}; command: "
        f"{args.command}; trigger: {args.trigger}; discovery: {args.discovery}",
        highlight=False,
    )
    try:
        rclpy.spin(node.node)
    except KeyboardInterrupt:
        pass
    finally:
        stats = {
            "steps": node.steps,
            "holds": node.holds,
            "compute": latency_percentiles(node.compute_latency_s),
        }
        _write(args.stats, stats)
        console.print(f"served {node.steps} control steps; compute latency {stats['compute']}")
        node.node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()


def cmd_sim_robot(args: argparse.Namespace) -> None:
    from rich.table import Table

    from sdrl_bench.deploy.robot import SimRobot
    from sdrl_bench.deploy.ros2 import SimRobotNode, latency_percentiles, loopback

    _need_ros2(args, "sim-robot")
    if args.episodes < 1:
        raise ValueError(f"--episodes {args.episodes}: at least 1")
    _check_out(args.out)
    video = None
    if args.video:
        from sdrl_bench.run.video import check_video_path

        video = check_video_path(args.video)
    robot = SimRobot(args.task, video=video)
    loopback(force=True)
    rclpy = _rclpy()
    from rclpy.executors import SingleThreadedExecutor

    rclpy.init()
    node = SimRobotNode(
        robot,
        list(range(args.seed, args.seed + args.episodes)),
        command=args.command,
        lockstep=args.lockstep,
        stall_after=args.stall_after,
        corrupt_after=args.corrupt_after,
        on_episode=lambda e: console.print(
            f"episode seed {e['seed']}: success {e['success']}, "
            f"events {({k: v for k, v in e['costs'].items() if v}) or 'none'}",
            highlight=False,
        ),
    )
    executor = SingleThreadedExecutor()
    executor.add_node(node.node)
    try:
        episodes = node.run(executor)
    finally:
        node.node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    robot.write_video()
    robot.close()
    table = Table(title=f"sim-robot: {args.task}, {len(episodes)} episodes over ROS 2")
    for column in ("seed", "success", "events", "held steps"):
        table.add_column(column)
    for e in episodes:
        events = ", ".join(f"{k} {v}" for k, v in e["costs"].items() if v) or "none"
        table.add_row(str(e["seed"]), str(e["success"]), events, str(e["held_steps"]))
    console.print(table)
    _write(
        args.out,
        {
            "task": args.task,
            "episodes": episodes,
            "round_trip": latency_percentiles(node.round_trip_s),
        },
    )
