"""Uniformly random actions from a seeded generator: the floor every learner must beat."""

from __future__ import annotations

import numpy as np


class RandomPolicy:
    """Uniform over [-1, 1]^4. ``seed`` fixes the action sequence (no global RNG)."""

    def __init__(self, action_dim: int = 4, seed: int = 0) -> None:
        self._dim = action_dim
        self._seed = seed
        self._rng = np.random.default_rng(seed)

    def reseed(self, episode_seed: int) -> None:
        """Per-episode stream from (policy seed, episode seed): reproducible episode by episode,
        and different for differently seeded policies on the same evaluation seeds."""
        self._rng = np.random.default_rng([self._seed, episode_seed])

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return self._rng.uniform(-1.0, 1.0, size=self._dim).astype(np.float32)
