"""SB3 callbacks of the runner: episode-cost tracking, multiplier updates, progress reports."""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from sdrl_bench.config.cost_names import COST_NAMES

Reporter = Callable[[int, dict[str, Any]], None]


class ConstraintCallback(BaseCallback):
    """Sums each training episode's cost vector; updates the multipliers from the mean over the
    last ``window`` episodes (after every episode, or for on-policy learners after every
    rollout, so the penalty is constant within one); logs both to SB3's logger. Also keeps the
    cost of the whole training run (``training_cost``: event steps per cost name since step 0,
    the safe-exploration figure Safety-Gymnasium and OmniSafe report)."""

    def __init__(
        self,
        multipliers: Any,
        window: int,
        update_on: str = "episode",
        reporter: Reporter | None = None,
        report_interval_s: float = 1.0,
        rate_window_s: float = 60.0,
    ) -> None:
        super().__init__()
        self.multipliers = multipliers
        self.recent: deque[np.ndarray] = deque(maxlen=window)
        self.recent_returns: deque[float] = deque(maxlen=window)
        self.update_on = update_on
        self.reporter = reporter
        self.report_interval_s = report_interval_s
        """The reporter is called at most this often (s), however slow the steps are."""
        self.rate_window_s = rate_window_s
        """Steps/s is measured over this much recent wall time (s), evaluations included, so
        the ETA neither uses the warm-up speed nor forgets the evaluations."""
        self._last_report = float("-inf")
        self._samples: deque[tuple[float, int]] = deque()
        self.rate_span_s = 0.0
        """Wall time the current speed is measured over (s)."""
        self._episode_cost = np.zeros(len(COST_NAMES))
        self.training_cost = np.zeros(len(COST_NAMES))
        """Event steps per cost, summed over every training step so far (resumes included)."""
        self._episode_return = 0.0
        self.extra: dict[str, Any] = {}
        """Set by the runner (last evaluation's success rate), shown by the reporter."""

    def _on_step(self) -> bool:
        info = self.locals["infos"][0]
        self._episode_cost += info["cost"]
        self.training_cost += info["cost"]
        self._episode_return += float(self.locals["rewards"][0])
        if self.locals["dones"][0]:
            self.recent.append(self._episode_cost.copy())
            self.recent_returns.append(self._episode_return)
            self._episode_cost[:] = 0.0
            self._episode_return = 0.0
            if self.update_on == "episode":
                self._update()
        if self.reporter is not None:
            now = time.monotonic()
            if now - self._last_report >= self.report_interval_s:
                self._last_report = now
                self.reporter(self.num_timesteps, self.stats())
        return True

    def _on_rollout_end(self) -> None:
        if self.update_on == "rollout":
            self._update()

    def _update(self) -> None:
        if not self.recent:
            return
        mean_cost = np.mean(self.recent, axis=0)
        for name, value in zip(COST_NAMES, mean_cost, strict=True):
            self.logger.record(f"cost/ep_{name}", float(value))
        if self.multipliers is not None:
            values = self.multipliers.update(mean_cost)
            for name, value in zip(COST_NAMES, values, strict=True):
                self.logger.record(f"lagrange/lambda_{name}", float(value))

    def _rate(self) -> float:
        """Env steps per wall-clock second over the last ``rate_window_s``; 0 until two
        samples of the window are apart (``rate_span_s`` says over how long it was measured:
        the first steps of a run, compilation and an empty buffer, say nothing of its speed)."""
        now = time.monotonic()
        self._samples.append((now, self.num_timesteps))
        while len(self._samples) > 2 and now - self._samples[1][0] >= self.rate_window_s:
            self._samples.popleft()
        (t_old, steps_old), (t_new, steps_new) = self._samples[0], self._samples[-1]
        self.rate_span_s = t_new - t_old
        if len(self._samples) >= 2 and t_new > t_old and steps_new > steps_old:
            return (steps_new - steps_old) / (t_new - t_old)
        return 0.0

    def stats(self) -> dict[str, Any]:
        stats: dict[str, Any] = {
            "steps_per_s": self._rate(),
            "rate_span_s": self.rate_span_s,
            "episode_cost": float(np.mean([c.sum() for c in self.recent])) if self.recent else None,
            "episode_return": float(np.mean(self.recent_returns)) if self.recent_returns else None,
            "lambda": None
            if self.multipliers is None
            else [float(v) for v in self.multipliers.values],
        }
        stats.update(self.extra)
        return stats

    def state_dict(self) -> dict[str, Any]:
        return {
            "recent": [c.tolist() for c in self.recent],
            "recent_returns": list(self.recent_returns),
            "training_cost": self.training_cost.tolist(),
            "episode_cost": self._episode_cost.tolist(),
            "episode_return": self._episode_return,
        }

    def training_cost_by_name(self) -> dict[str, int]:
        return {n: int(c) for n, c in zip(COST_NAMES, self.training_cost, strict=True)}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.recent.extend(np.asarray(c) for c in state["recent"])
        self.recent_returns.extend(state["recent_returns"])
        # Checkpoints written before training cost was recorded resume with it unknown (0);
        # before the episode in progress was kept, with a new episode (so nothing of it).
        self.training_cost[:] = state.get("training_cost", 0.0)
        self._episode_cost[:] = state.get("episode_cost", 0.0)
        self._episode_return = float(state.get("episode_return", 0.0))
