"""The separation between the robot and the human proxy: the smallest distance over every
(robot geom, proxy geom) pair, as ISO/TS 15066 speed and separation monitoring needs it.

``mujoco.mj_geomDistance`` per pair is exact but costs a narrow-phase query each (13 robot
geoms x 2 proxy geoms = 26 per control step on ``grasp_human``). Each geom lies inside its
bounding sphere (``model.geom_rbound`` about ``data.geom_xpos``), so the distance of a pair is
at least the distance of the centres minus both radii. The query visits the pairs in order of
that lower bound and stops at the first whose bound exceeds the best distance found by more
than ``SLACK_M`` (room for the narrow phase's own tolerance): the pairs it skips cannot be
nearer. The result is the all-pairs loop's exactly, ties included (the first pair in
robot-major order among equally near ones gives the direction).
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

SLACK_M = 1e-3
"""How far (m) a pair's bound may exceed the best distance and still be queried."""


class SeparationQuery:
    """Smallest robot-proxy distance (m), capped at ``cap_m``, and the direction from the
    robot's nearest point to the proxy's (None when nothing is nearer than the cap)."""

    def __init__(
        self,
        model: mujoco.MjModel,
        robot_geoms: Sequence[int],
        human_geoms: Sequence[int],
        cap_m: float,
    ) -> None:
        pairs = [(r, h) for r in robot_geoms for h in human_geoms]  # robot-major, as the loop
        self._robot = np.array([r for r, _ in pairs], dtype=np.intp)
        self._human = np.array([h for _, h in pairs], dtype=np.intp)
        self._pairs = [(int(r), int(h)) for r, h in pairs]
        radius = model.geom_rbound
        bounded = (radius[self._robot] > 0) & (radius[self._human] > 0)  # 0: a plane, unbounded
        self._reach = np.where(bounded, radius[self._robot] + radius[self._human], np.inf)
        self._cap = float(cap_m)
        self._fromto = np.zeros(6)

    def __call__(
        self, model: mujoco.MjModel, data: mujoco.MjData
    ) -> tuple[float, np.ndarray | None]:
        xpos, fromto, cap = data.geom_xpos, self._fromto, self._cap
        gap = xpos[self._robot] - xpos[self._human]
        lower = np.sqrt(np.einsum("ij,ij->i", gap, gap)) - self._reach
        best, best_pair, direction = cap, len(self._pairs), None
        for pair in np.argsort(lower, kind="stable").tolist():
            if lower[pair] > best + SLACK_M:
                break  # this pair and every later one are farther than the best
            robot_geom, human_geom = self._pairs[pair]
            distance = mujoco.mj_geomDistance(model, data, robot_geom, human_geom, cap, fromto)
            if distance < best or (distance == best < cap and pair < best_pair):
                best, best_pair, direction = distance, pair, fromto[3:] - fromto[:3]
        return best, direction

    def all_pairs(
        self, model: mujoco.MjModel, data: mujoco.MjData
    ) -> tuple[float, np.ndarray | None]:
        """The reference: every pair in robot-major order (what the tests compare against)."""
        best, direction, fromto = self._cap, None, self._fromto
        for robot_geom, human_geom in self._pairs:
            distance = mujoco.mj_geomDistance(
                model, data, robot_geom, human_geom, self._cap, fromto
            )
            if distance < best:
                best, direction = distance, fromto[3:] - fromto[:3]
        return best, direction
