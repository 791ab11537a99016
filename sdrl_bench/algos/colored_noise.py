"""Temporally correlated exploration for the squashed-Gaussian policy (pink noise).

SAC and TQC explore by drawing a fresh standard-normal ``eps`` at every step,
``a = tanh(mu + sigma * eps)``: white noise, whose excursions grow only as the square root of
the time, so once the entropy coefficient has fallen (``sigma`` about 0.1 of a 2.5 cm step
here) the TCP wanders a few millimetres around the mean path. Eberhard et al., "Pink Noise Is
All You Need: Colored Noise Exploration in Deep Reinforcement Learning" (ICLR 2023) draw the
``eps`` of a whole episode at once from a Gaussian process with power spectrum ``1 / f**beta``
instead (``beta`` 0: white, 1: pink, 2: red / Brownian-like): each step's ``eps`` is still
standard normal, but consecutive steps are correlated, so the same ``sigma`` moves the
gripper centimetres along a direction for several steps.

Only the behaviour policy changes: the actor and critic losses sample white noise as before
(the entropy term is the policy's, not the behaviour's), and evaluation is deterministic.
"""

from __future__ import annotations

import numpy as np
from colorednoise import powerlaw_psd_gaussian
from stable_baselines3.common.noise import ActionNoise


class ColoredActionNoise(ActionNoise):
    """Per-episode sequences of correlated standard-normal ``eps``, one per env and action
    dimension, consumed one step at a time.

    Not additive noise: ``TQC._sample_action`` puts these ``eps`` in place of the policy's
    white draws. SB3 calls ``reset`` when an episode ends (for that env); a sequence that runs
    out (an episode longer than ``sequence_steps``) is replaced by a fresh one.
    """

    def __init__(
        self, beta: float, action_dim: int, sequence_steps: int, n_envs: int = 1, seed: int = 0
    ) -> None:
        if beta < 0:
            raise ValueError(f"noise colour beta must be >= 0, got {beta}")
        if sequence_steps < 1:
            raise ValueError(f"sequence_steps must be >= 1, got {sequence_steps}")
        super().__init__()
        self.beta = float(beta)
        self.action_dim = int(action_dim)
        self.sequence_steps = int(sequence_steps)
        self.n_envs = int(n_envs)
        self._rng = np.random.default_rng(seed)
        self._eps = np.zeros((self.n_envs, self.action_dim, self.sequence_steps))
        self._step = np.zeros(self.n_envs, dtype=np.int64)
        for index in range(self.n_envs):
            self._draw(index)

    def _draw(self, index: int) -> None:
        self._eps[index] = powerlaw_psd_gaussian(
            self.beta, (self.action_dim, self.sequence_steps), random_state=self._rng
        )
        self._step[index] = 0

    def __call__(self) -> np.ndarray:
        """The next ``eps`` of every env, shape (n_envs, action_dim)."""
        out = np.empty((self.n_envs, self.action_dim))
        for index in range(self.n_envs):
            if self._step[index] >= self.sequence_steps:
                self._draw(index)
            out[index] = self._eps[index, :, self._step[index]]
            self._step[index] += 1
        return out

    def reset(self, indices: list[int] | None = None) -> None:
        """A new sequence for the envs whose episode ended (all when ``indices`` is None)."""
        for index in range(self.n_envs) if indices is None else indices:
            self._draw(index)

    def __repr__(self) -> str:
        return f"ColoredActionNoise(beta={self.beta}, sequence_steps={self.sequence_steps})"
