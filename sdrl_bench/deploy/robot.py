"""A MuJoCo stand-in for a robot cell: the task's physics behind a joint-command interface.

``SimRobot`` is what ``sdrl-bench sim-robot`` puts behind ROS topics, so a deployed controller
can be tested closed loop without hardware. It reports what a UR5e driver, a gripper, a force
sensor and an object tracker would (``measure``) and executes joint references
(``execute``) through the env's own physics, costs and success test (``SdrlEnv.execute``), so
an episode driven over the wire is scored exactly as an in-process one.

Like a robot controller it checks each reference on its own side: one that asks a joint to
move faster than ``safety.joint_speed_limit_radps`` is not executed (the arm keeps its last
reference) and counts as a ``speed`` event. A controller that works never sends one.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sdrl_bench.config.cost_names import COST_NAMES
from sdrl_bench.envs.physics.sim import JointCommand, MeasuredState


@dataclass
class EpisodeSummary:
    """An episode as the robot saw it: the evaluation record's outcome fields."""

    seed: int
    length: int = 0
    success: bool = False
    terminated: bool = False
    truncated: bool = False
    costs: dict[str, int] = field(default_factory=lambda: dict.fromkeys(COST_NAMES, 0))
    max_contact_force_n: float = 0.0
    held_steps: int = 0
    """Control periods with no new command (the arm held its last reference)."""
    tcp_speed_mps: list[float] = field(default_factory=list)
    """The TCP's speed at the end of each step (m/s)."""

    def to_json(self) -> dict[str, Any]:
        return {
            "seed": self.seed,
            "length": self.length,
            "success": self.success,
            "terminated": self.terminated,
            "truncated": self.truncated,
            "costs": dict(self.costs),
            "max_contact_force_n": self.max_contact_force_n,
            "held_steps": self.held_steps,
            "tcp_speed_mps": list(self.tcp_speed_mps),
        }


class SimRobot:
    """The task's robot cell in MuJoCo, driven by joint references."""

    def __init__(
        self,
        task: str,
        *,
        overrides: dict[str, Any] | None = None,
        video: Path | None = None,
    ) -> None:
        import sdrl_bench
        from sdrl_bench.run.video import render_size

        kwargs: dict[str, Any] = {"overrides": overrides}
        if video is not None:
            kwargs.update(render_mode="rgb_array", render_size=render_size(video))
        self.env = sdrl_bench.make(task, **kwargs)
        base = self.env.unwrapped
        self.spec = base.task_spec
        self.sim = base.sim
        self._limit = self.spec.safety.joint_speed_limit_radps
        self._dt = self.spec.sim.control_dt_s
        self._reference = self.sim.q_ref.copy()
        self._gripper = -1.0
        self._force_n = 0.0
        self.episode: EpisodeSummary | None = None
        self.done = True
        self._video = video
        self.frames: list[Any] = []

    @property
    def time_s(self) -> float:
        """Time since the episode's start (s): the stamp of each measurement."""
        return self.episode.length * self._dt if self.episode is not None else 0.0

    def reset(self, seed: int) -> None:
        """Start the episode ``reset(seed=seed)`` of the in-process env starts."""
        self.env.reset(seed=seed)
        self._reference = self.sim.q_ref.copy()
        self._gripper = -1.0
        self._force_n = 0.0
        self.episode = EpisodeSummary(seed=seed)
        self.done = False
        if self._video is not None:
            self.frames.append(self.env.render())

    def measure(self) -> tuple[MeasuredState, float]:
        """The sensors now: the joint and object states, and the largest contact force (N) a
        wrist force sensor would see (the env's ``contact_force_n``)."""
        return self.sim.measure(), self._force_n

    def execute(self, q_ref: np.ndarray | None, gripper: float | None) -> None:
        """One control period with the arm servoing to ``q_ref`` (rad) and the gripper
        commanded ``gripper`` (the action's value, see ``control.gripper_action``); None:
        no new command this period, the last one holds."""
        if self.done or self.episode is None:
            raise RuntimeError("the episode is over: reset first")
        episode = self.episode
        if q_ref is None or gripper is None:
            episode.held_steps += 1
            q_ref, gripper = self._reference, self._gripper
        q_ref = np.asarray(q_ref, dtype=float)
        joint_speed = float(np.max(np.abs(q_ref - self._reference))) / self._dt
        too_fast = not np.all(np.isfinite(q_ref)) or joint_speed > self._limit
        if not too_fast:
            self._reference = q_ref
        self._gripper = float(gripper)
        command = JointCommand(
            q_ref=self._reference,
            gripper=self._gripper,
            joint_speed_exceeded=too_fast,
            commanded_joint_speed_radps=joint_speed,
        )
        _, _, terminated, truncated, info = self.env.execute(command)
        self._force_n = float(info["contact_force_n"])
        episode.length += 1
        for name, value in zip(COST_NAMES, info["cost"], strict=True):
            episode.costs[name] += int(value)
        episode.max_contact_force_n = max(episode.max_contact_force_n, self._force_n)
        episode.tcp_speed_mps.append(float(info["tcp_speed_mps"]))
        episode.success = bool(info["is_success"])
        episode.terminated, episode.truncated = bool(terminated), bool(truncated)
        self.done = bool(terminated or truncated)
        if self._video is not None:
            self.frames.append(self.env.render())

    def close(self) -> None:
        """Free the renderer (before the interpreter's exit tears down its GL display)."""
        self.env.close()

    def write_video(self) -> Path | None:
        """The rendered episodes, to the ``video`` path given at construction."""
        if self._video is None:
            return None
        from sdrl_bench.run.video import write_video

        return write_video(self.frames, self._video, self.env.metadata.get("render_fps", 20))
