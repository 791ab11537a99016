"""An ISO/TS 15066 speed-and-separation-monitoring (SSM) safety filter around any policy.

``SsmShield`` wraps a task env with a person (``scene.human``) and filters each commanded TCP
step before the env executes it, the way a cobot controller's safety function would: from the
separation, the person's approach speed and the protective separation distance measured at the
last step (``info``), it predicts the separation one control step ahead and keeps the largest
fraction ``k`` in [0, 1] of the commanded step for which the predicted separation stays at least
``S_p`` (at the speed that fraction implies) plus ``margin_m``. When no fraction is safe it
stops (zero step) until the person has withdrawn. The gripper command passes unchanged; a
policy never sees the filtered action.

The prediction is conservative: the robot is assumed to move straight toward the person and the
person to keep approaching for ``lookahead_steps`` control steps. The robot's speed is what the
cost measures, the TCP's at the end of the step: the servo covers the reference's lead on the
TCP as well as the new step (a fast policy leaves up to a few centimetres of lead, and its TCP
runs at up to twice the commanded step's speed), and it does not brake below the TCP's present
speed within one step. So a fraction ``k`` of the step ``s`` implies the speed
``max(|lead + k s| / dt, |v_TCP|)``; a step back that cancels the lead is a brake and passes.

It is not a learning method; it shows that the costs are avoidable while the task stays
solvable (``scripted_ssm``), and a user can put it around a learned policy (``shield: ssm`` in
a baseline file) to train or evaluate a shielded agent. Behind ``contact`` as well, it filters
last: its output is what the env executes.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from sdrl_bench.config.baseline import SHIELD_VERSIONS
from sdrl_bench.config.person_spec import SsmSpec
from sdrl_bench.envs.costs import protective_separation_distance_m
from sdrl_bench.envs.shield_base import Shield, largest_fraction

_BISECTION_STEPS = 12

VERSION = SHIELD_VERSIONS["ssm"]
"""Bumped (in ``config.baseline.SHIELD_VERSIONS``) with any change to what the shield lets
through. 2: the robot's speed predicted from the reference's lead and the TCP's velocity, not
the commanded step alone; the shield filters after the contact shield."""


class SsmShield(Shield):
    """Scales ``action[:3]`` down as the separation approaches ``S_p``; stops below it."""

    NAME = "ssm"

    def __init__(self, env: gym.Env, *, margin_m: float = 0.03, lookahead_steps: int = 2) -> None:
        """``margin_m``: kept beyond ``S_p`` (m); ``lookahead_steps``: control steps the
        prediction extrapolates both speeds over."""
        super().__init__(env)
        spec = env.unwrapped.task_spec
        if spec.safety.ssm is None:
            raise ValueError(f"task {spec.name} has no person: the SSM shield needs scene.human")
        if margin_m < 0 or lookahead_steps < 1:
            raise ValueError("margin_m must be >= 0 and lookahead_steps >= 1")
        self._ssm: SsmSpec = spec.safety.ssm
        self._sim = env.unwrapped.sim
        self._dt = spec.sim.control_dt_s
        self._max_step = spec.control.max_tcp_step_m
        self._margin = margin_m
        self._lookahead = lookahead_steps
        self._last: dict[str, float] | None = None

    def clear(self) -> None:
        """Forget the episode: no measurement yet, no intervention."""
        super().clear()
        self._last = None

    def step(self, action: np.ndarray) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        act, scale = self.filter(action)
        obs, reward, terminated, truncated, info = self.env.step(act)
        self.observe(separation_m=info["separation_m"], human_speed_mps=info["human_speed_mps"])
        info["shield_scale"] = scale
        info.setdefault("executed_action", np.clip(act, -1.0, 1.0))  # an inner shield's wins
        return obs, reward, terminated, truncated, info

    def filter(self, action: np.ndarray) -> tuple[np.ndarray, float]:
        """The action with its TCP step scaled by the safe fraction, and that fraction
        (counts interventions)."""
        act = np.asarray(action, dtype=np.float64).copy()
        scale = self.safe_fraction(act)
        if scale < 1.0:
            self.interventions += 1
            act[:3] *= scale
        return act, scale

    def observe(self, *, separation_m: float, human_speed_mps: float) -> None:
        """What the last step measured: the separation (m) and the hand's approach speed
        (m/s), whose change the next prediction extrapolates."""
        previous = self._last["human_speed_mps"] if self._last else 0.0
        self._last = {
            "separation_m": separation_m,
            "human_speed_mps": human_speed_mps,
            "human_speed_change_mps": human_speed_mps - previous,
        }

    def parameters(self) -> dict[str, float]:
        return {"margin_m": self._margin, "lookahead_steps": self._lookahead}

    def get_state(self) -> dict[str, Any]:
        return {"last": None if self._last is None else dict(self._last), **super().get_state()}

    def set_state(self, state: dict[str, Any]) -> None:
        super().set_state(state)
        self._last = None if state["last"] is None else dict(state["last"])

    def safe_fraction(self, action: np.ndarray) -> float:
        """The largest fraction of the commanded step that keeps the predicted separation."""
        if self._last is None:
            return 1.0
        step_m = np.clip(action[:3], -1.0, 1.0) * self._max_step
        if not step_m.any():
            return 1.0
        lead_m = self._sim.tcp_ref_m - self._sim.tcp_pos_m
        coasting_mps = float(np.linalg.norm(self._sim.tcp_vel_mps))
        separation = self._last["separation_m"]
        # A reaching hand accelerates: extrapolate its approach speed over the lookahead.
        rising = max(0.0, self._last["human_speed_change_mps"])
        v_h = self._last["human_speed_mps"] + rising * self._lookahead
        horizon = self._lookahead * self._dt

        def safe(k: float) -> bool:
            v_r = max(float(np.linalg.norm(lead_m + k * step_m)) / self._dt, coasting_mps)
            ahead = separation - (v_h + v_r) * horizon
            return ahead >= protective_separation_distance_m(self._ssm, v_h, v_r) + self._margin

        if safe(1.0):
            return 1.0
        if not safe(0.0):
            return 0.0
        return largest_fraction(safe, _BISECTION_STEPS)
