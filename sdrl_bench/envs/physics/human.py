"""The human-arm proxy's motion: one seeded reach into the workspace and back per episode.

A person standing across the table reaches with one arm: the hand waits at its start point,
moves in a straight line to a target point with a minimum-jerk profile (the smooth
point-to-point profile of human reaching, Flash & Hogan 1985), dwells, and withdraws along the
same line. The trajectory is a closed-form function of time, drawn once per episode from the
episode's generator, so it never depends on what the robot does (a kinematic proxy: nothing
pushes it).

Minimum jerk over a distance ``L`` in time ``T``: ``s(u) = L (10u^3 - 15u^4 + 6u^5)``,
``u = t / T``, with peak speed ``1.875 L / T`` at ``u = 1/2``; a reach with peak speed ``v``
therefore takes ``T = 1.875 L / v``.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from sdrl_bench.config.person_spec import HumanSpec

PEAK_SPEED_FACTOR = 1.875
"""Peak over mean speed of a minimum-jerk move."""


@dataclass(frozen=True, slots=True)
class HumanTrajectory:
    """One episode's reach; positions of the hand centre in the world frame (m)."""

    start_m: np.ndarray
    target_m: np.ndarray
    delay_s: float
    move_s: float
    """Duration of the reach, and of the withdrawal (s)."""
    dwell_s: float
    quat: np.ndarray
    """Orientation of the proxy body: its z axis points from the elbow to the hand, along
    the reach."""

    def _phase(self, t: float) -> tuple[str, float, float]:
        """Which part of the reach time ``t`` (s) falls in, and there the minimum-jerk
        progress ``s`` and its derivative ``ds/du`` (0 while resting): ``reach``, ``back``
        (the withdrawal), ``dwell`` (at the target) or ``rest`` (at the start)."""
        t_reach = t - self.delay_s
        t_back = t_reach - self.move_s - self.dwell_s
        if 0.0 < t_reach < self.move_s:
            return ("reach", *_min_jerk(t_reach / self.move_s))
        if 0.0 < t_back < self.move_s:
            return ("back", *_min_jerk(t_back / self.move_s))
        if self.move_s <= t_reach and t_back <= 0.0:
            return "dwell", 0.0, 0.0
        return "rest", 0.0, 0.0

    def state(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Hand centre position (m) and velocity (m/s) at time ``t`` (s) after the reset."""
        position, velocity = self.motion(t)
        return np.array(position), np.array(velocity)

    def motion(self, t: float) -> tuple[list[float], list[float]]:
        """``state(t)`` as Python floats: per axis the arithmetic numpy does elementwise on
        the arrays (the step's bookkeeping runs on floats)."""
        phase, s, ds = self._phase(t)
        start, target = self.start_m.tolist(), self.target_m.tolist()
        position = _along(phase, s, start, target)
        if phase == "reach" or phase == "back":
            rate = (ds if phase == "reach" else -ds) / self.move_s
            return position, [rate * (b - a) for a, b in zip(start, target, strict=True)]
        return position, [0.0, 0.0, 0.0]

    def position(self, t: float) -> list[float]:
        """``motion(t)[0]`` without the velocity: the physics step moves the proxy five times
        per control step and needs only this."""
        phase, s, _ = self._phase(t)
        return _along(phase, s, self.start_m.tolist(), self.target_m.tolist())

    def still_between(self, t0: float, t1: float) -> bool:
        """Whether ``state`` gives one and the same position at every time in [t0, t1] (s):
        both ends in the same resting phase (before the reach, the dwell, after the
        withdrawal). Uses ``state``'s own arithmetic, which is monotone in ``t``."""
        r0, r1 = t0 - self.delay_s, t1 - self.delay_s
        b0, b1 = r0 - self.move_s - self.dwell_s, r1 - self.move_s - self.dwell_s
        before = r1 <= 0.0
        dwelling = self.move_s <= r0 and b1 <= 0.0
        after = self.move_s <= b0
        return before or dwelling or after


def _along(phase: str, s: float, start: list[float], target: list[float]) -> list[float]:
    """The hand's position (m) at minimum-jerk progress ``s`` of ``phase`` (``_phase``)."""
    if phase == "reach":
        return [a + s * (b - a) for a, b in zip(start, target, strict=True)]
    if phase == "back":
        return [b - s * (b - a) for a, b in zip(start, target, strict=True)]
    return target if phase == "dwell" else start


def _min_jerk(u: float) -> tuple[float, float]:
    """Normalised position and its derivative with respect to ``u``."""
    u2 = u * u
    return u2 * u * (10.0 - 15.0 * u + 6.0 * u2), 30.0 * u2 * (1.0 - 2.0 * u + u2)


def sample_trajectory(
    spec: HumanSpec,
    rng: np.random.Generator,
    *,
    frame_origin_m: np.ndarray,
    table_top_z_m: float,
    cube_xy_m: np.ndarray,
    tcp_start_m: np.ndarray,
) -> HumanTrajectory:
    """Draw one reach; every random number comes from ``rng``, in a fixed order. Heights are
    above the actual table top (raised in the disturbance variants), x and y relative to the
    task frame."""
    start = np.array(
        [
            frame_origin_m[0] + rng.uniform(*spec.start_x_m),
            frame_origin_m[1] + rng.uniform(*spec.start_y_m),
            table_top_z_m + rng.uniform(*spec.start_z_m),
        ]
    )
    on_path = spec.target == "path" or (spec.target == "mixed" and rng.random() < 0.5)
    anchor_xy = (cube_xy_m + tcp_start_m[:2]) / 2 if on_path else np.asarray(cube_xy_m)
    radius = rng.uniform(*spec.target_offset_m)
    angle = rng.uniform(-np.pi / 2, np.pi / 2)  # the person's side of the anchor (+x)
    target = np.array(
        [
            anchor_xy[0] + radius * np.cos(angle),
            anchor_xy[1] + radius * np.sin(angle),
            table_top_z_m + rng.uniform(*spec.target_z_m),
        ]
    )
    peak = rng.uniform(*spec.peak_speed_mps)
    delay = rng.uniform(*spec.start_delay_s)
    dwell = rng.uniform(*spec.dwell_s)
    length = float(np.linalg.norm(target - start))
    quat = np.zeros(4)
    mujoco.mju_quatZ2Vec(quat, (target - start) / max(length, 1e-9))
    return HumanTrajectory(
        start_m=start,
        target_m=target,
        delay_s=delay,
        move_s=max(PEAK_SPEED_FACTOR * length / peak, 1e-3),
        dwell_s=dwell,
        quat=quat,
    )
