"""The separation between the robot and the human proxy: the smallest distance over every
(robot geom, proxy geom) pair, as ISO/TS 15066 speed and separation monitoring needs it.

``mujoco.mj_geomDistance`` per pair is exact but costs a narrow-phase query each (13 robot
geoms x 2 proxy geoms = 26 per control step on ``grasp_human``). Each geom lies inside its
bounding sphere (``model.geom_rbound`` about ``data.geom_xpos``), so the distance of a pair is
at least the distance of the centres minus both radii. The query asks the last call's
nearest pair first (or, with none, the pair of the smallest such lower bound), then every other
pair in robot-major order whose bound does not exceed the best distance found so far by more
than ``SLACK_M`` (room for the narrow phase's own tolerance): the pairs it skips cannot be
nearer. The result is the all-pairs loop's exactly, ties included (the first pair in
robot-major order among equally near ones gives the direction). The bounds are a few in-place
ufunc calls on preallocated buffers, with no sort: on this per-step path numpy's per-call
cost, not the arithmetic, is what counts.

Each pair is passed to ``mj_geomDistance`` with the geom of the lower ``mjtGeom`` type first.
MuJoCo documents ``fromto`` as running from the first geom to the second, but up to 3.3.x its
native-CCD path (``mjc_Convex``: the arm's meshes against the proxy's capsules) swaps the pair
to type order and then reports ``fromto`` in the swapped order, while its other collision
functions swap it back (fixed upstream in 3.4, commit 85e9cff "don't flip geoms for
nativeccd"). With the lower type first no swap happens on either path or version, so the
first point is on the first geom; the distance is the same number either way (MuJoCo computes
it in type order regardless).
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from sdrl_bench.envs.physics.vec3 import Vec3

SLACK_M = 1e-3
"""How far (m) a pair's bound may exceed the best distance and still be queried."""


class SeparationQuery:
    """Smallest robot-proxy distance (m), capped at ``cap_m``, and the direction from the
    robot's nearest point to the proxy's, as three Python floats (None when nothing is
    nearer than the cap)."""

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
        self._both = np.stack([self._robot, self._human])
        """Each pair's robot geom, then its proxy geom: both centres in one ``take``."""
        self._pairs = [(int(r), int(h)) for r, h in pairs]
        geom_type = model.geom_type
        self._queries = [
            (r, h, True) if geom_type[r] <= geom_type[h] else (h, r, False) for r, h in self._pairs
        ]
        """Per pair: the geom ``mj_geomDistance`` gets first, the second, and whether the first
        is the robot's (see the module docstring)."""
        radius = model.geom_rbound
        bounded = (radius[self._robot] > 0) & (radius[self._human] > 0)  # 0: a plane, unbounded
        self._reach = np.where(bounded, radius[self._robot] + radius[self._human], np.inf)
        self._cap = float(cap_m)
        self._fromto = np.zeros(6)
        self._best_fromto = np.zeros(6)
        self._last = len(pairs)
        """The last call's nearest pair (``len(pairs)``: none), asked first next time."""
        n = len(pairs)
        self._centres = np.zeros((2, n, 3))
        self._robot_xpos, self._human_xpos = self._centres  # views, made once
        self._bound = np.zeros(n)
        self._ones = np.ones(3)

    def lower_bounds(self, data: mujoco.MjData) -> np.ndarray:
        """Each pair's lower bound on its distance (m): centre distance minus both bounding
        radii (``inf`` for a pair with an unbounded geom). A view of a reused buffer."""
        gap, bound = self._robot_xpos, self._bound
        data.geom_xpos.take(self._both, axis=0, out=self._centres, mode="clip")  # valid indices
        np.subtract(gap, self._human_xpos, out=gap)
        np.multiply(gap, gap, out=gap)
        np.matmul(gap, self._ones, out=bound)
        np.sqrt(bound, out=bound)
        return np.subtract(bound, self._reach, out=bound)

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> tuple[float, Vec3 | None]:
        bounds = self.lower_bounds(data)
        nearest = int(bounds.argmin())
        cap, pairs = self._cap, self._queries
        best, best_pair = cap, len(pairs)
        if bounds[nearest] > cap + SLACK_M:
            return cap, None  # every pair is farther than the cap
        # Asked first: the last call's nearest pair (the arm and the hand move a few cm per
        # step, so it is usually still the nearest and its distance prunes the most), else
        # the pair of the smallest bound. The order changes only how many pairs are asked.
        start = self._last if self._last < len(pairs) else nearest
        bound_of = bounds.tolist()
        # Two point buffers, swapped when a pair becomes the best: no copy per improvement.
        scratch, kept = self._fromto, self._best_fromto
        for turn, pair in enumerate((start, *range(len(pairs)))):
            if bound_of[pair] > best + SLACK_M or (turn and pair == start):
                continue  # farther than the best: cannot be nearer (or already asked)
            first, second, _ = pairs[pair]
            distance = mujoco.mj_geomDistance(model, data, first, second, cap, scratch)
            if distance < best or (distance == best < cap and pair < best_pair):
                best, best_pair = distance, pair
                scratch, kept = kept, scratch
        self._last = best_pair
        if best_pair == len(pairs):
            return best, None
        return best, _direction(kept, pairs[best_pair][2])

    def all_pairs(self, model: mujoco.MjModel, data: mujoco.MjData) -> tuple[float, Vec3 | None]:
        """The reference: every pair in robot-major order (what the tests compare against)."""
        best, direction, fromto = self._cap, None, self._fromto
        for first, second, robot_first in self._queries:
            distance = mujoco.mj_geomDistance(model, data, first, second, self._cap, fromto)
            if distance < best:
                best, direction = distance, _direction(fromto, robot_first)
        return best, direction


def _direction(fromto: np.ndarray, robot_first: bool) -> Vec3:
    """From the robot's point of ``mj_geomDistance``'s ``fromto`` to the proxy's (m)."""
    x0, y0, z0, x1, y1, z1 = fromto.tolist()
    if robot_first:
        return (x1 - x0, y1 - y0, z1 - z0)
    return (x0 - x1, y0 - y1, z0 - z1)
