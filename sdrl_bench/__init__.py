"""sdrl-bench: a constrained-RL benchmark for safe robot manipulation (UR5e grasp tasks).

``import sdrl_bench`` registers every task's Gymnasium id; ``sdrl_bench.make`` builds one by CLI
name or id.
"""

from __future__ import annotations

from typing import Any

__version__ = "0.1.0"


def make(name_or_id: str, *, reward: str = "base", safety_gymnasium: bool = False, **kwargs: Any):
    """Build a task env: ``make("grasp_obstacle", reward="sd")``.

    ``overrides={"safety.force_limit_n": 150.0}`` changes spec fields (an unknown key is an
    error); ``safety_gymnasium=True`` returns the 6-tuple view.
    """
    from sdrl_bench.envs.env import SafetyGymnasiumEnv, SdrlEnv

    env = SdrlEnv(task=name_or_id, reward=reward, **kwargs)
    return SafetyGymnasiumEnv(env) if safety_gymnasium else env


def _register() -> None:
    from sdrl_bench.envs.tasks.registry import register_all

    register_all()


_register()

__all__ = ["__version__", "make"]
