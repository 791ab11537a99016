"""Lagrange multipliers, one per cost, for ``max E[R] s.t. E[C_i] <= d_i`` (pure numpy).

* ``DualAscent``: projected gradient ascent on the dual, ``l <- clip(l + lr (J_c - d), 0, max)``.
* ``PidLagrangian``: Stooke, Achiam & Abbeel (2020), "Responsive Safety in RL by PID Lagrangian
  Methods": ``l = clip(kp e + I + kd max(0, J_c - J_c_prev), 0, max)`` with
  ``I <- max(0, I + ki e)`` and ``e = J_c - d``. The integral is the dual-ascent term; the
  proportional and derivative terms damp the oscillations plain ascent shows.

``J_c`` is the mean per-episode cost over the recent training episodes. State round-trips through
``state_dict`` / ``load_state_dict`` (checkpoints, resume).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sdrl_bench.config.baseline import MultiplierSpec


class DualAscent:
    def __init__(self, spec: MultiplierSpec, limits: np.ndarray) -> None:
        self.spec = spec
        self.limits = np.asarray(limits, dtype=np.float64)
        self.values = np.full(len(self.limits), spec.init, dtype=np.float64)

    def update(self, episode_costs: np.ndarray) -> np.ndarray:
        error = np.asarray(episode_costs, dtype=np.float64) - self.limits
        self.values = np.clip(self.values + self.spec.lr * error, 0.0, self.spec.max_value)
        return self.values

    def state_dict(self) -> dict[str, Any]:
        return {"values": self.values.tolist()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.values = np.asarray(state["values"], dtype=np.float64)


class PidLagrangian(DualAscent):
    def __init__(self, spec: MultiplierSpec, limits: np.ndarray) -> None:
        super().__init__(spec, limits)
        self.integral = np.full(len(self.limits), spec.init, dtype=np.float64)
        self.previous_costs: np.ndarray | None = None

    def update(self, episode_costs: np.ndarray) -> np.ndarray:
        costs = np.asarray(episode_costs, dtype=np.float64)
        error = costs - self.limits
        self.integral = np.maximum(0.0, self.integral + self.spec.lr * error)
        rise = np.zeros_like(costs) if self.previous_costs is None else costs - self.previous_costs
        self.previous_costs = costs
        raw = self.spec.kp * error + self.integral + self.spec.kd * np.maximum(0.0, rise)
        self.values = np.clip(raw, 0.0, self.spec.max_value)
        return self.values

    def state_dict(self) -> dict[str, Any]:
        prev = None if self.previous_costs is None else self.previous_costs.tolist()
        return {
            "values": self.values.tolist(),
            "integral": self.integral.tolist(),
            "previous_costs": prev,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        super().load_state_dict(state)
        self.integral = np.asarray(state["integral"], dtype=np.float64)
        prev = state["previous_costs"]
        self.previous_costs = None if prev is None else np.asarray(prev, dtype=np.float64)


def make_multipliers(kind: str, spec: MultiplierSpec, limits: np.ndarray) -> DualAscent:
    if kind == "lagrangian":
        return DualAscent(spec, limits)
    if kind == "pid":
        return PidLagrangian(spec, limits)
    raise ValueError(f"unknown constraint handling {kind!r}; valid: lagrangian, pid")
