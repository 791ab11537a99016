"""The hooks a kind of task implements; the env calls them and owns nothing task-specific."""

from __future__ import annotations

from abc import ABC, abstractmethod

import gymnasium as gym
import numpy as np

from sdrl_bench.config.task_spec import TaskSpec
from sdrl_bench.envs.physics.sim import InitialState, SimStep, Simulator


class Task(ABC):
    """A kind of task: initial-state distribution, observation, grasp and success rules.

    Rewards and costs are shared across kinds (``rewards.py``, ``costs.py``); a kind supplies
    the task-specific facts they are computed from.
    """

    def __init__(self, spec: TaskSpec, sim: Simulator) -> None:
        self.spec = spec
        self.sim = sim

    @abstractmethod
    def observation_space(self) -> gym.spaces.Box: ...

    def observation_layout(self) -> list[dict[str, object]]:
        """Named blocks of the observation vector with units (exported policies document it)."""
        size = self.observation_space().shape[0]
        return [{"name": "observation", "start": 0, "stop": size, "unit": "", "meaning": ""}]

    @abstractmethod
    def sample_initial_state(self, rng: np.random.Generator) -> InitialState:
        """Draw every random quantity of the episode from ``rng`` (and nothing else)."""

    @abstractmethod
    def observation(self, grasped: bool) -> np.ndarray:
        """A fresh array (never a view of simulator memory)."""

    @abstractmethod
    def is_grasped(self, step: SimStep) -> bool: ...

    @abstractmethod
    def distance_m(self) -> float:
        """TCP-to-object distance, the paper's ``d`` (m)."""

    def is_success(self, grasped: bool, distance_m: float) -> bool:
        return grasped and distance_m <= self.spec.success.distance_threshold_m
