"""Lagrange multipliers, one per cost, for ``max E[R] s.t. E[C_i] <= d_i`` (pure numpy).

* ``DualAscent``: projected gradient ascent on the dual, ``l <- clip(l + lr (J_c - d), 0, max)``.
* ``PidLagrangian``: Stooke, Achiam & Abbeel (2020), "Responsive Safety in RL by PID Lagrangian
  Methods": ``l = clip(kp e + I + kd max(0, J_c - J_c_prev), 0, max)`` with
  ``I <- max(0, I + ki e)`` and ``e = J_c - d``. The integral is the dual-ascent term; the
  proportional and derivative terms damp the oscillations plain ascent shows.

``J_c`` is the mean per-episode cost over the recent training episodes. A cost in the
baseline's ``multiplier.unconstrained_costs`` keeps a multiplier of 0 (no penalty). State
round-trips through ``state_dict`` / ``load_state_dict`` (checkpoints, resume).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sdrl_bench.config.baseline import MultiplierSpec


class DualAscent:
    def __init__(self, spec: MultiplierSpec, limits: np.ndarray) -> None:
        self.spec = spec
        self.limits = np.asarray(limits, dtype=np.float64)
        self.active = np.ones(len(self.limits), dtype=bool)
        """Per cost, whether its multiplier moves (``limits`` in ``COST_NAMES`` order when the
        spec leaves a cost unconstrained)."""
        if spec.unconstrained_costs:
            self.active = np.asarray(spec.active(), dtype=bool)
            if self.active.shape != self.limits.shape:
                raise ValueError(f"{len(self.limits)} limits for {len(self.active)} costs")
        self.values = np.where(self.active, spec.init, 0.0)

    def update(self, episode_costs: np.ndarray) -> np.ndarray:
        error = np.asarray(episode_costs, dtype=np.float64) - self.limits
        raw = np.clip(self.values + self.spec.lr * error, 0.0, self.spec.max_value)
        self.values = np.where(self.active, raw, 0.0)
        return self.values

    def state_dict(self) -> dict[str, Any]:
        return {"values": self.values.tolist()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.values = np.asarray(state["values"], dtype=np.float64)


class PidLagrangian(DualAscent):
    def __init__(self, spec: MultiplierSpec, limits: np.ndarray) -> None:
        super().__init__(spec, limits)
        self.integral = self.values.copy()
        self.previous_costs: np.ndarray | None = None

    def update(self, episode_costs: np.ndarray) -> np.ndarray:
        costs = np.asarray(episode_costs, dtype=np.float64)
        error = costs - self.limits
        self.integral = np.where(
            self.active, np.maximum(0.0, self.integral + self.spec.lr * error), 0.0
        )
        rise = np.zeros_like(costs) if self.previous_costs is None else costs - self.previous_costs
        self.previous_costs = costs
        raw = self.spec.kp * error + self.integral + self.spec.kd * np.maximum(0.0, rise)
        self.values = np.where(self.active, np.clip(raw, 0.0, self.spec.max_value), 0.0)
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
