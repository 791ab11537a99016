"""What every safety shield shares: a wrapper between a policy and the task env that changes a
commanded action before the env executes it, counts the steps it changed, and records itself.

A shield is one module with a ``Shield`` subclass plus its registration: its name and version
in ``config.baseline.SHIELD_VERSIONS`` (bumped with any change to what it lets through) and
its place in ``envs.factory``'s order. ``provenance.shield`` records each one's ``record()``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar

import gymnasium as gym

from sdrl_bench.config.baseline import SHIELD_VERSIONS


class Shield(gym.Wrapper):
    """A safety filter around a task env; subclasses filter in ``step``."""

    NAME: ClassVar[str]
    """The shield's name in baseline files, ``eval --shield`` and ``provenance.shield``."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.interventions = 0
        """Steps of the current episode whose command the shield changed."""

    @property
    def version(self) -> int:
        return SHIELD_VERSIONS[self.NAME]

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self.clear()
        return obs, info

    def clear(self) -> None:
        """Forget the episode (a shield with more memory forgets that too): no intervention."""
        self.interventions = 0

    def parameters(self) -> dict[str, Any]:
        """The filter's settings, as a results file records them."""
        raise NotImplementedError

    def record(self) -> dict[str, Any]:
        """This shield's entry in ``provenance.shield``."""
        return {"name": self.NAME, "version": self.version, "parameters": self.parameters()}

    def get_state(self) -> dict[str, Any]:
        """The shield's memory of the episode in progress (for a checkpoint)."""
        return {"interventions": self.interventions}

    def set_state(self, state: dict[str, Any]) -> None:
        self.interventions = int(state["interventions"])


def largest_fraction(within: Callable[[float], bool], halvings: int) -> float:
    """The largest fraction ``k`` of a step for which ``within(k)`` holds, by bisection of
    [0, 1] (``halvings`` times: to 2^-halvings of the step), for a ``within`` that holds at 0
    and not at 1."""
    low, high = 0.0, 1.0
    for _ in range(halvings):
        mid = (low + high) / 2
        low, high = (mid, high) if within(mid) else (low, mid)
    return low
