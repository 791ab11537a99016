"""A replay buffer that also stores each transition's cost vector (SB3 extension point).

For the off-policy Lagrangian baselines the penalty ``lambda . c`` is applied when a batch is
sampled, with the multipliers of that moment, so old transitions are re-priced as the
multipliers move (applying it at collection time would freeze stale multipliers into the
buffer). Pickling keeps only the filled part, so a checkpoint of a 1e6-slot buffer holding 5k
transitions is small.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.type_aliases import ReplayBufferSamples

from sdrl_bench.config.cost_names import COST_NAMES

_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts", "costs")


class CostReplayBuffer(ReplayBuffer):
    demonstration_steps = 0
    demonstration_share = 0.0
    last_demonstration_rows = 0
    """The last batch's first this many rows came from the demonstration steps."""
    reward_scale = 1.0
    """Factor on each sampled (penalised) reward: the learner's targets, not the task's
    reward (``hyperparameters.reward_scale``; a class default, so older pickles have it)."""
    cost_indices: Any = None
    """For a cost critic (``cost_critic``): the cost columns whose (n-step discounted) returns
    each sample also leaves in ``last_cost_returns``; None: not computed."""
    last_cost_returns: Any = None

    def __init__(
        self,
        *args: Any,
        n_costs: int = len(COST_NAMES),
        n_steps: int = 1,
        gamma: float = 0.99,
        **kwargs: Any,
    ) -> None:
        super().__init__(*args, **kwargs)
        if self.n_envs != 1:
            raise ValueError("CostReplayBuffer supports one env (the runner trains on one)")
        if n_steps < 1:
            raise ValueError(f"hyperparameters.n_steps must be >= 1, got {n_steps}")
        if n_steps > 1 and self.optimize_memory_usage:
            raise ValueError("hyperparameters.n_steps > 1 needs optimize_memory_usage: false")
        self.n_steps = n_steps
        self.gamma = gamma
        self.costs = np.zeros((self.buffer_size, self.n_envs, n_costs), dtype=np.float32)
        self.multipliers: Any = None
        """Object with a ``values`` array (one per cost); None means no penalty."""
        self.demonstration_steps = 0
        """The first this many slots hold demonstration transitions (``demonstrations``)."""
        self.demonstration_share = 0.0
        """Fraction of each batch drawn from them (0: uniform over the buffer, SB3's)."""

    def sample(self, batch_size: int, env=None) -> ReplayBufferSamples:  # type: ignore[no-untyped-def, override]
        """SB3's uniform sample, or a fixed share of it from the demonstration slots (until the
        buffer wraps and overwrites them)."""
        n_demo = round(self.demonstration_share * batch_size)
        self.last_demonstration_rows = 0
        if n_demo == 0 or self.full or self.pos <= self.demonstration_steps:
            return super().sample(batch_size, env=env)
        self.last_demonstration_rows = n_demo
        demo = np.random.randint(0, self.demonstration_steps, size=n_demo)
        rest = np.random.randint(0, self.pos, size=batch_size - n_demo)
        return self._get_samples(np.concatenate([demo, rest]), env=env)

    def add(self, obs, next_obs, action, reward, done, infos) -> None:  # type: ignore[no-untyped-def, override]
        self.costs[self.pos] = np.array([info["cost"] for info in infos], dtype=np.float32)
        super().add(obs, next_obs, action, reward, done, infos)

    def _multiplier_values(self) -> np.ndarray | None:
        if self.multipliers is None:
            return None
        lam = np.asarray(self.multipliers.values, dtype=np.float32)
        return lam if lam.any() else None

    def _get_samples(self, batch_inds: np.ndarray, env=None) -> ReplayBufferSamples:  # type: ignore[no-untyped-def]
        if getattr(self, "n_steps", 1) > 1:
            return self._n_step_samples(batch_inds, env)
        samples = super()._get_samples(batch_inds, env)
        if self.cost_indices is not None:
            costs = self.costs[batch_inds, 0][:, self.cost_indices]
            self.last_cost_returns = self.to_torch(costs)
        lam = self._multiplier_values()
        scale = self.reward_scale
        if lam is None and scale == 1.0:
            return samples
        rewards = samples.rewards
        if lam is not None:
            penalty = self.costs[batch_inds, 0] @ lam
            rewards = rewards - self.to_torch(penalty.reshape(-1, 1))
        if scale != 1.0:
            rewards = rewards * scale
        return samples._replace(rewards=rewards.to(th.float32))

    def _n_step_samples(self, batch_inds: np.ndarray, env=None) -> ReplayBufferSamples:  # type: ignore[no-untyped-def]
        """n-step transitions starting at ``batch_inds`` (one env: column 0)."""
        np.random.randint(0, self.n_envs, size=batch_inds.shape)  # SB3's env draw: same RNG use
        n = self.n_steps
        window = (batch_inds[:, None] + np.arange(n)[None, :]) % self.buffer_size
        rewards = self._normalize_reward(self.rewards[window, 0], env)
        lam = self._multiplier_values()
        if lam is not None:
            rewards = rewards - self.costs[window, 0] @ lam
        scale = self.reward_scale
        if scale != 1.0:
            rewards = rewards * np.float32(scale)
        # The newest slot ends a window (its successor is not written yet, or is the oldest).
        ends = np.logical_or(self.dones[window, 0], self.timeouts[window, 0])
        ends |= window == (self.pos - 1) % self.buffer_size
        stop = np.where(ends.any(axis=1), ends.argmax(axis=1), n - 1)
        used = np.arange(n)[None, :] <= stop[:, None]
        powers = self.gamma ** np.arange(n, dtype=np.float32)
        returns = (rewards * powers * used).sum(axis=1, keepdims=True)
        if self.cost_indices is not None:
            costs = self.costs[window, 0][:, :, self.cost_indices]
            weights = (powers * used)[:, :, None]
            self.last_cost_returns = self.to_torch((costs * weights).sum(axis=1))
        last = (batch_inds + stop) % self.buffer_size
        dones = self.dones[last, 0] * (1.0 - self.timeouts[last, 0])
        discounts = self.gamma ** (stop + 1).astype(np.float32)
        return ReplayBufferSamples(
            observations=self.to_torch(self._normalize_obs(self.observations[batch_inds, 0], env)),
            actions=self.to_torch(self.actions[batch_inds, 0]),
            next_observations=self.to_torch(
                self._normalize_obs(self.next_observations[last, 0], env)
            ),
            dones=self.to_torch(dones.reshape(-1, 1).astype(np.float32)),
            rewards=self.to_torch(returns.astype(np.float32)),
            discounts=self.to_torch(discounts.reshape(-1, 1)),
        )

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        filled = self.buffer_size if self.full else self.pos
        for name in _ARRAYS:
            state[name] = state[name][:filled].copy()
        state["multipliers"] = None
        state["last_cost_returns"] = None
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        for name in _ARRAYS:
            part = state[name]
            full = np.zeros((state["buffer_size"], *part.shape[1:]), dtype=part.dtype)
            full[: len(part)] = part
            state[name] = full
        self.__dict__.update(state)
