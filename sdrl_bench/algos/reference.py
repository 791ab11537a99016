"""The reference-policy families (``scripted``, ``random``): nothing to train; the policy is
built from the task spec (and the seed)."""

from __future__ import annotations

from typing import Any

from sdrl_bench.algos.lagrange import DualAscent
from sdrl_bench.algos.sb3 import plain
from sdrl_bench.config.baseline import BaselineSpec


def build_scripted(
    baseline: BaselineSpec, env: Any, seed: int, multipliers: DualAscent | None
) -> Any:
    from sdrl_bench.policies import ScriptedGraspPolicy

    return ScriptedGraspPolicy(env.unwrapped.task_spec, **plain(dict(baseline.hyperparameters)))


def build_random(
    baseline: BaselineSpec, env: Any, seed: int, multipliers: DualAscent | None
) -> Any:
    from sdrl_bench.policies import RandomPolicy

    return RandomPolicy(seed=seed)
