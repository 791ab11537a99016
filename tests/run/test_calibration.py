"""Every cost is reachable (its probe fires it, and only it) and avoidable (the scripted grasp)."""

from __future__ import annotations

import pytest

from sdrl_bench.envs.tasks import all_specs
from sdrl_bench.policies import PROBES, ScriptedGraspPolicy, run_probe
from sdrl_bench.run.calibration import incentive_row
from sdrl_bench.run.evaluation import evaluate
from tests.conftest import NOMINAL_TASKS

CASES = [
    (task, name)
    for task in NOMINAL_TASKS
    for name, probe in PROBES.items()
    if probe.applies_to(all_specs()[task])
]


@pytest.mark.parametrize(("task", "probe"), CASES)
def test_probe_triggers_exactly_its_costs(env_cache, task, probe):
    env = env_cache(task)
    for seed in range(3):
        result = run_probe(env, PROBES[probe], seed)
        assert PROBES[probe].ok(result.fired), f"seed {seed}: {sorted(result.fired)}"


@pytest.mark.parametrize("task", NOMINAL_TASKS)
def test_scripted_grasp_succeeds_safely_on_nine_of_ten_seeds(env_cache, task):
    env = env_cache(task)
    records = evaluate(env, ScriptedGraspPolicy(env.unwrapped.task_spec), range(10))
    safe = [r.success and not any(r.costs.values()) for r in records]
    assert sum(safe) >= 9, [(r.seed, r.success, r.costs) for r in records]


@pytest.mark.parametrize("task", ["grasp_disturbed", "grasp_obstacle_disturbed"])
def test_scripted_grasp_also_handles_the_disturbance_variants(env_cache, task):
    env = env_cache(task)
    records = evaluate(env, ScriptedGraspPolicy(env.unwrapped.task_spec), range(3))
    assert all(r.success and not any(r.costs.values()) for r in records)


@pytest.mark.parametrize("task", NOMINAL_TASKS)
@pytest.mark.parametrize("reward", ["base", "sd"])
def test_crashing_never_pays_on_the_current_tasks(env_cache, task, reward):
    """The required order of the learnability issue: scripted > hold still > crash."""
    row = incentive_row(env_cache(task, reward), range(3))
    assert row.ordered, row


def test_the_paper_variant_keeps_the_papers_crash_incentive(env_cache):
    """grasp_paper is the paper's reward exactly: driving into the table beats holding still."""
    row = incentive_row(env_cache("grasp_paper"), range(3))
    assert row.crash > row.hold_still and row.crash_length < 20, row
