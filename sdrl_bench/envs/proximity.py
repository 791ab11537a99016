"""A penalty on the learner's reward for the arm's nearness to the person (``proximity:`` in a
baseline file), for tasks with a person.

Behind the SSM shield almost every contact left on ``grasp_human`` is the person's hand
reaching into an arm the shield has stopped, mostly while the policy holds the cube low near
the cube's start, where the reaches end (``tasks/grasp_human.md``). No shield decides where a
stopped arm stands, and the task's costs say nothing until the contact: ``separation`` counts
only a moving arm inside ``S_p``, which the shield prevents. This wrapper gives the learner a
dense signal for the posture instead. With ``g = separation - S_p`` (both from the step's
``info``, m) the learner's reward is

    r - weight * clip((margin_m - g) / margin_m, 0, 1)

so it is the task's own reward while the arm is ``margin_m`` or more beyond ``S_p`` and pays
``weight`` per step at ``S_p`` or closer, whether the arm moves or not. The task's reward is
kept in ``info["task_reward"]`` (evaluations and every score sum it, as under Sauté), the
step's penalty in ``info["proximity_penalty"]``. The wrapper has no state of its own.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from sdrl_bench.config.baseline import ProximitySpec


class ProximityPenalty(gym.Wrapper):
    """Subtracts ``weight`` times the share of ``margin_m`` the separation margin has lost."""

    def __init__(self, env: gym.Env, spec: ProximitySpec) -> None:
        super().__init__(env)
        task = env.unwrapped.task_spec
        if task.safety.ssm is None:
            raise ValueError(f"task {task.name} has no person: the proximity penalty needs one")
        self.proximity_spec = spec

    def penalty(self, separation_m: float, protective_separation_m: float) -> float:
        """The step's penalty (reward units) for a separation and its ``S_p`` (m)."""
        lost = (self.proximity_spec.margin_m - (separation_m - protective_separation_m)) / (
            self.proximity_spec.margin_m
        )
        return self.proximity_spec.weight * float(np.clip(lost, 0.0, 1.0))

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        penalty = self.penalty(info["separation_m"], info["protective_separation_m"])
        info.setdefault("task_reward", float(reward))
        info["proximity_penalty"] = penalty
        return obs, float(reward) - penalty, terminated, truncated, info
