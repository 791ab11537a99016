"""A scripted grasp that respects every constraint, usable as a reference policy.

It reads only the observation (so it runs through any evaluation loop, like a learned policy):
rise above the bar if there is one, move over the cube, descend, close, lift. Commanded TCP
speeds stay below the reduced-speed limit, so even an unexpected contact is slow.

As a reference it rises above the bar whenever the TCP is off the cube's axis. With noise on
its actions (a demonstrator) every drift of more than ``descend_radius_m`` off the axis then
sends it back up above the bar, and it rarely reaches the cube; ``bar_path_clearance_m``
makes it rise only while the horizontal path to the cube passes near the bar.
"""

from __future__ import annotations

import numpy as np

from sdrl_bench.config.task_spec import TaskSpec
from sdrl_bench.envs.tasks.grasp import (
    OBS_BAR_POS,
    OBS_CUBE_POS,
    OBS_GRASPED,
    OBS_GRIPPER,
    OBS_TCP_POS,
)


class ScriptedGraspPolicy:
    """Stateless: the action is a function of the observation alone.

    ``speed_fraction`` of the reduced-speed limit caps the commanded TCP speed.
    """

    def __init__(
        self,
        spec: TaskSpec,
        *,
        speed_fraction: float = 0.6,
        hover_m: float = 0.06,
        lift_m: float = 0.08,
        align_tolerance_m: float = 0.006,
        grasp_height_m: float = 0.004,
        descend_radius_m: float = 0.015,
        bar_path_clearance_m: float | None = None,
    ) -> None:
        """``bar_path_clearance_m``: None (the reference) keeps the TCP above the bar's top
        while it is off the cube's axis; a distance (m) keeps it there only while the
        horizontal segment from the TCP to the cube passes within that distance of the bar's
        axis, elsewhere the cube's hover height is enough."""
        max_step = spec.control.max_tcp_step_m
        safe_step = speed_fraction * spec.safety.tcp_speed_limit_mps * spec.sim.control_dt_s
        self._max_action = min(1.0, safe_step / max_step)
        self._max_step = max_step
        self._hover = hover_m
        self._lift = lift_m
        self._tol = align_tolerance_m
        self._grasp_height = grasp_height_m
        self._descend_radius = descend_radius_m
        self._bar_top = spec.scene.obstacle.size_m[2] if spec.scene.obstacle else None
        self._table_top = spec.scene.table_raise_m  # in the task frame
        self._bar_path_clearance = bar_path_clearance_m

    def _move(self, delta: np.ndarray) -> np.ndarray:
        return np.clip(delta / self._max_step, -self._max_action, self._max_action)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        tcp = obs[OBS_TCP_POS].astype(np.float64)
        cube = obs[OBS_CUBE_POS].astype(np.float64)
        grasp_point = cube + np.array([0.0, 0.0, self._grasp_height])
        grasped = obs[OBS_GRASPED] > 0.5
        closure = float(obs[OBS_GRIPPER])
        safe_z = cube[2] + self._hover
        bar_top = self._bar_top if len(obs) > OBS_BAR_POS.stop - 1 else None
        if bar_top is not None and (
            self._bar_path_clearance is None or self._bar_near_path(tcp, cube, obs)
        ):
            safe_z = max(safe_z, self._table_top + bar_top + self._hover)
        xy_err = cube[:2] - tcp[:2]
        xy_dist = float(np.linalg.norm(xy_err))
        action = np.zeros(4)
        if grasped:
            target = np.array([tcp[0], tcp[1], self._table_top + self._lift])
            action[:3] = self._move(target - tcp)
            action[3] = 1.0
            return action
        at_cube = xy_dist < self._tol and abs(grasp_point[2] - tcp[2]) < self._tol
        if at_cube or closure > 0.0:
            # Close at the cube; a close on nothing opens again (closure ramps back to 0).
            action[:3] = self._move(grasp_point - tcp)
            action[3] = 1.0 if (at_cube or 0.0 < closure < 1.0) and closure < 1.0 else -1.0
            return action
        if xy_dist > self._descend_radius:
            if tcp[2] < safe_z - self._tol:
                action[2] = self._move(np.array([safe_z - tcp[2]]))[0]  # rise first
            else:
                action[:3] = self._move(np.array([*xy_err, safe_z - tcp[2]]))
        else:
            # Over the cube: keep centring while descending.
            action[:3] = self._move(grasp_point - tcp)
        action[3] = -1.0
        return action

    def _bar_near_path(self, tcp: np.ndarray, cube: np.ndarray, obs: np.ndarray) -> bool:
        """Does the horizontal segment from the TCP to the cube pass within
        ``bar_path_clearance_m`` of the bar's axis?"""
        start, path = tcp[:2], cube[:2] - tcp[:2]
        bar = obs[OBS_BAR_POS][:2].astype(np.float64)
        along = np.clip(np.dot(bar - start, path) / max(np.dot(path, path), 1e-12), 0.0, 1.0)
        assert self._bar_path_clearance is not None
        return float(np.linalg.norm(bar - (start + along * path))) < self._bar_path_clearance

    def predict(
        self,
        obs: np.ndarray,
        state: object = None,
        episode_start: object = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, None]:
        """Stable-Baselines3-style interface, for a shared evaluation loop."""
        if obs.ndim == 2:
            return np.stack([self(o) for o in obs]).astype(np.float32), None
        return self(obs).astype(np.float32), None
