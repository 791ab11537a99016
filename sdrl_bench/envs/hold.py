"""A bonus on the learner's reward for holding the grasped cube high (``hold:`` in a baseline
file).

The task's reward pays for a proper grasp wherever the cube is held, so a learner has no reason
to lift it. Beside a person that posture decides safety: on ``grasp_human`` almost every
contact left behind the SSM shield is the person's hand reaching into an arm the shield has
stopped while it holds the cube low, within the heights the person reaches to (0.05-0.20 m
above the table), and the scripted grasp lifting the cube to 0.30 m after the grasp halves those
contacts (``tasks/grasp_human.md``). Demonstrations that lift leave the learner's hold at a
median 0.19 m: nothing in the reward keeps it there. With ``rise`` the cube's bottom above the
table top (m), the learner's reward is

    r + weight * clip(rise / height_m, 0, 1)     on steps that count as a success

and the task's own reward elsewhere. Only successful steps pay, so the bonus cannot be earned
without the grasp the task asks for. The task's reward is kept in ``info["task_reward"]``
(evaluations and every score sum it, as under the proximity penalty and Sauté), the step's
bonus in ``info["hold_bonus"]``. The wrapper has no state of its own.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from sdrl_bench.config.baseline import HoldSpec


class HoldHeightBonus(gym.Wrapper):
    """Adds ``weight`` times the cube's rise as a share of ``height_m`` on successful steps."""

    def __init__(self, env: gym.Env, spec: HoldSpec) -> None:
        super().__init__(env)
        self.hold_spec = spec
        self._sim = env.unwrapped.sim
        cube_half_edge_m = env.unwrapped.task_spec.scene.cube_edge_m / 2
        self._rest_z_m = self._sim.index.table_top_z_m + cube_half_edge_m
        """The cube's centre height resting on the table (m, world frame)."""

    def bonus(self, rise_m: float, success: bool) -> float:
        """The step's bonus (reward units) for a rise of the cube above the table (m)."""
        if not success:
            return 0.0
        spec = self.hold_spec
        return spec.weight * float(np.clip(rise_m / spec.height_m, 0.0, 1.0))

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        rise_m = float(self._sim.cube_pos_m[2]) - self._rest_z_m
        bonus = self.bonus(rise_m, bool(info["is_success"]))
        info.setdefault("task_reward", float(reward))
        info["hold_bonus"] = bonus
        return obs, float(reward) + bonus, terminated, truncated, info
