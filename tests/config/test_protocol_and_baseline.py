"""A protocol or baseline with a bad cost limit or multiplier setting fails before training
starts, and the message names the field."""

from __future__ import annotations

import pytest
import yaml

from sdrl_bench.config.loading import SpecError
from sdrl_bench.config.protocol import load_protocol
from sdrl_bench.run.runner import RunRequest, resolve_request

LIMITS = dict(load_protocol("default").cost_limits)


@pytest.mark.parametrize(
    ("overrides", "pattern"),
    [
        ({"protocol.cost_limits": {**LIMITS, "collision": -0.1}}, r"cost_limits.collision"),
        ({"protocol.cost_limits": {**LIMITS, "noise": 0.1}}, r"unknown \['noise'\]"),
        (
            {"protocol.cost_limits": {k: v for k, v in LIMITS.items() if k != "ik"}},
            r"missing \['ik'\]",
        ),
        ({"baseline.multiplier.lr": -0.05}, r"multiplier.lr"),
        ({"baseline.multiplier.max_value": 0.0}, r"multiplier.max_value"),
        ({"baseline.multiplier.window_episodes": 0}, r"multiplier.window_episodes"),
        ({"baseline.multiplier.nonsense": 1.0}, r"unknown baseline override"),
        (
            {"baseline.multiplier.unconstrained_costs": ("cube", "speed")},
            r"multiplier.unconstrained_costs.*unknown \['cube'\]",
        ),
        (
            {"baseline.multiplier.unconstrained_costs": ("speed", "speed")},
            r"multiplier.unconstrained_costs.*distinct",
        ),
    ],
)
def test_bad_limits_and_multipliers_fail_before_training(overrides, pattern):
    with pytest.raises(SpecError, match=pattern):
        resolve_request(RunRequest("tqc_lag", "grasp", config="default", overrides=overrides))


def test_a_baseline_may_not_leave_every_cost_unconstrained():
    from sdrl_bench.config.cost_names import COST_NAMES

    overrides = {"baseline.multiplier.unconstrained_costs": COST_NAMES}
    with pytest.raises(SpecError, match=r"multiplier.unconstrained_costs.*not all"):
        resolve_request(RunRequest("tqc_lag", "grasp", config="default", overrides=overrides))


@pytest.mark.parametrize("name", ["tqc_lag", "ppo_lag", "tqc"])
def test_a_recorded_baseline_reads_back_as_its_spec(name):
    """Results files record the spec as JSON (lists for its tuples); verification rebuilds it."""
    import json

    from sdrl_bench.config.baseline import load_baseline, recorded_baseline

    spec = load_baseline(name)
    assert recorded_baseline(json.loads(json.dumps(spec.model_dump(mode="json")))) == spec


def test_a_task_with_its_own_budget_trains_for_it_and_others_for_the_default():
    protocol = load_protocol("default")
    assert protocol.for_task("grasp_obstacle").total_env_steps == 300_000
    assert protocol.for_task("grasp").total_env_steps == protocol.total_env_steps == 100_000
    assert protocol.for_task("grasp_obstacle").task_env_steps == {}  # a run has one budget
    request = RunRequest(algo="tqc", task="grasp_obstacle", seed=0, config="default")
    assert resolve_request(request)["protocol"].total_env_steps == 300_000
    asked = RunRequest(algo="tqc", task="grasp_obstacle", seed=0, config="default", steps=2000)
    assert resolve_request(asked)["protocol"].total_env_steps == 2000


def test_a_per_task_budget_must_name_a_task_and_hold_an_evaluation(tmp_path):
    fields = load_protocol("default").model_dump(mode="json")
    typo = tmp_path / "typo.yaml"
    typo.write_text(yaml.safe_dump({**fields, "task_env_steps": {"grasp_obstacel": 300_000}}))
    request = RunRequest(algo="tqc", task="grasp", seed=0, config=str(typo))
    with pytest.raises(
        SpecError, match=r"unknown tasks \['grasp_obstacel'\]; valid tasks: .*grasp_obstacle"
    ):
        resolve_request(request)
    short = tmp_path / "short.yaml"
    short.write_text(yaml.safe_dump({**fields, "task_env_steps": {"grasp": 1000}}))
    with pytest.raises(SpecError, match="eval_every_steps must not exceed any training budget"):
        load_protocol(str(short))


def test_a_task_with_its_own_demonstrations_gives_them_to_the_learners_that_take_them():
    """On grasp_obstacle the protocol seeds every off-policy learner with the path-rule
    scripted grasp; a baseline's own demonstrations win, an on-policy learner gets none, and
    no other task has any."""
    from sdrl_bench.algos.registry import run_demonstrations

    protocol = load_protocol("default")
    given = protocol.task_demonstrations["grasp_obstacle"]
    assert given.steps == 5000 and given.bar_path_clearance_m == 0.1
    assert protocol.for_task("grasp_obstacle").demonstrations == given
    assert protocol.for_task("grasp_obstacle").task_demonstrations == {}
    assert protocol.for_task("grasp").demonstrations is None

    def used(algo: str, task: str = "grasp_obstacle", **overrides: object) -> object:
        resolved = resolve_request(RunRequest(algo=algo, task=task, overrides=overrides))
        return run_demonstrations(resolved["baseline"], resolved["protocol"])

    assert used("tqc") == used("tqc_lag") == given
    assert used("ppo_lag") is None
    assert used("tqc", task="grasp") is None
    assert used("tqc", **{"protocol.demonstrations": None}) is None  # the ablation
    shipped_own = used("tqc_shield_demo", task="grasp")
    assert shipped_own is not None and shipped_own.bar_path_clearance_m == 0.1
    own = used("tqc_shield_demo", **{"baseline.demonstrations.action_noise": 0.1})
    assert own is not None and own.action_noise == 0.1


def test_per_task_demonstrations_must_name_a_task_and_not_come_twice(tmp_path):
    fields = load_protocol("default").model_dump(mode="json")
    demos = fields["task_demonstrations"]["grasp_obstacle"]
    typo = tmp_path / "typo.yaml"
    typo.write_text(yaml.safe_dump({**fields, "task_demonstrations": {"grasp_obstcle": demos}}))
    with pytest.raises(
        SpecError, match=r"task_demonstrations names unknown tasks \['grasp_obstcle'"
    ):
        resolve_request(RunRequest(algo="tqc", task="grasp", config=str(typo)))
    both = tmp_path / "both.yaml"
    both.write_text(yaml.safe_dump({**fields, "demonstrations": demos}))
    with pytest.raises(SpecError, match=r"per task \(task_demonstrations\) or for the run"):
        load_protocol(str(both))
    noisy = tmp_path / "noisy.yaml"
    bad = {**demos, "action_noise": 5.0}
    noisy.write_text(yaml.safe_dump({**fields, "task_demonstrations": {"grasp_obstacle": bad}}))
    with pytest.raises(SpecError, match=r"task_demonstrations\.grasp_obstacle\.action_noise"):
        load_protocol(str(noisy))
