"""A joint-speed shield: ISO 10218's joint-speed limit met by a shorter step, not a refused one.

The task's safety layer refuses a commanded TCP step whose IK solution moves a joint faster than
``safety.joint_speed_limit_radps`` (the ``speed`` cost): the arm holds its reference, and a
deterministic policy that keeps commanding that step stays where it is. Near a singular or a
folded pose a full step can ask several rad/s of a joint even though a shorter step in the same
direction is well within the limit. ``JointSpeedShield`` keeps the largest fraction ``k`` in
[0, 1] of the commanded TCP step whose IK solution stays within ``speed_fraction`` of the limit
(bisection on ``k``, each candidate solved exactly as the safety layer will solve it), so the
arm moves the commanded way at a speed it may. A step the IK cannot solve at all passes
unchanged: the safety layer's ``ik`` rule refuses it as before.

It filters last (innermost), after the contact and SSM shields: it only shortens what they let
through, and a step it shortens would otherwise have been refused (no motion), so the executed
reference never moves faster toward an object or the person than either of those would have it.
The gripper command passes unchanged; the policy never sees the filtered action.
Deterministic: a function of the simulator's state.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from sdrl_bench.config.baseline import SHIELD_VERSIONS
from sdrl_bench.envs.shield_base import Shield, largest_fraction

_BISECTION_STEPS = 10

VERSION = SHIELD_VERSIONS["joint_speed"]
"""Bumped (in ``config.baseline.SHIELD_VERSIONS``) with any change to what the shield lets
through. 1: the first."""


class JointSpeedShield(Shield):
    """Scales ``action[:3]`` down to the joint-speed limit where the full step exceeds it."""

    NAME = "joint_speed"

    def __init__(self, env: gym.Env, *, speed_fraction: float = 0.95) -> None:
        """``speed_fraction``: of ``safety.joint_speed_limit_radps``, the most a shortened step
        may ask of a joint."""
        super().__init__(env)
        spec = env.unwrapped.task_spec
        if not 0.0 < speed_fraction <= 1.0:
            raise ValueError("speed_fraction must be in (0, 1]")
        if spec.control.action_latency_steps:
            raise ValueError(
                f"task {spec.name} delays actions by {spec.control.action_latency_steps} "
                "steps: the joint-speed shield filters the step the safety layer executes now"
            )
        self._sim = env.unwrapped.sim
        self._fraction = speed_fraction
        self._allowed_radps = speed_fraction * spec.safety.joint_speed_limit_radps
        self._limit_radps = spec.safety.joint_speed_limit_radps

    def step(self, action: np.ndarray) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        act, scale = self.filter(action)
        obs, reward, terminated, truncated, info = self.env.step(act)
        info["joint_speed_scale"] = scale
        info.setdefault("executed_action", act)  # innermost: this one (``filter`` clipped it)
        return obs, reward, terminated, truncated, info

    def filter(self, action: np.ndarray) -> tuple[np.ndarray, float]:
        """The action with its TCP step shortened to the joint-speed limit, and the fraction
        kept (counts interventions)."""
        act = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        speed = self._sim.joint_speed_of(act)
        if speed is None or speed <= self._limit_radps:
            return act, 1.0  # within the limit, or for the IK rule to refuse
        low = largest_fraction(lambda k: self._within(act, k), _BISECTION_STEPS)
        self.interventions += 1
        shortened = act.copy()
        shortened[:3] *= low
        return shortened, low

    def _within(self, act: np.ndarray, k: float) -> bool:
        candidate = act.copy()
        candidate[:3] *= k
        speed = self._sim.joint_speed_of(candidate)
        return speed is not None and speed <= self._allowed_radps

    def parameters(self) -> dict[str, float]:
        return {"speed_fraction": self._fraction}
