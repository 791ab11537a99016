"""A check shared by the tests of the learner-only reward terms (``proximity``, ``hold``)."""

from __future__ import annotations

from typing import Any

from sdrl_bench.config.baseline import load_baseline
from sdrl_bench.envs.factory import baseline_env
from sdrl_bench.policies.scripted import ScriptedGraspPolicy
from sdrl_bench.run.evaluation import run_episode


def shaped_env_scores_like_its_base(
    task: str, baseline: str, base: str, wrapper: type, **policy: Any
) -> Any:
    """Build ``baseline``'s env on ``task`` (asserting its outermost layer is ``wrapper``),
    run the scripted grasp (``policy`` its keyword arguments) in it and in ``base``'s env, and
    assert the episode scores alike: the same costs and the task's return, whatever the
    learner's reward adds. Returns the baseline's spec."""
    spec = load_baseline(baseline)
    shaped = baseline_env(task, spec)
    reference = baseline_env(task, load_baseline(base))
    assert isinstance(shaped, wrapper)
    ours = run_episode(shaped, ScriptedGraspPolicy(shaped.unwrapped.task_spec, **policy), seed=3)
    theirs = run_episode(
        reference, ScriptedGraspPolicy(reference.unwrapped.task_spec, **policy), seed=3
    )
    assert ours.costs == theirs.costs and ours.episode_return == theirs.episode_return
    return spec
