"""An entry's baseline settings are compared with the shipped file's as they act on its task."""

from __future__ import annotations

from typing import Any

from sdrl_bench.config.baseline import load_baseline
from sdrl_bench.leaderboard import baseline_settings


def _entry(task: str, clearance: float | None) -> dict[str, Any]:
    """A results file's run and baseline: tqc_shield_demo with the demonstrator's
    ``bar_path_clearance_m`` as given (None: a dump written before the field existed)."""
    baseline = load_baseline("tqc_shield_demo").model_dump(mode="json")
    demonstrations = dict(baseline["demonstrations"])
    demonstrations.pop("bar_path_clearance_m")
    if clearance is not None:
        demonstrations["bar_path_clearance_m"] = clearance
    baseline["demonstrations"] = demonstrations
    return {"run": {"algo": "tqc_shield_demo", "task": task}, "provenance": {"baseline": baseline}}


def test_the_shipped_demonstrator_clears_the_bar_on_its_path():
    assert load_baseline("tqc_shield_demo").demonstrations.bar_path_clearance_m == 0.1


def test_a_setting_that_acts_only_with_a_bar_leaves_other_tasks_entries_official():
    for task in ("grasp", "grasp_human"):
        assert baseline_settings.deviations(_entry(task, None)) == []
        assert baseline_settings.digest(_entry(task, None)) == baseline_settings.digest(
            _entry(task, 0.1)
        )


def test_on_a_task_with_a_bar_the_setting_decides():
    old, new = _entry("grasp_obstacle", None), _entry("grasp_obstacle", 0.1)
    (reason,) = baseline_settings.deviations(old)
    assert reason == "baseline.demonstrations.bar_path_clearance_m: null (official 0.1)"
    assert baseline_settings.deviations(new) == []
    assert baseline_settings.digest(old) != baseline_settings.digest(new)


def test_a_task_this_code_does_not_know_compares_every_setting():
    assert baseline_settings.deviations(_entry("someone_elses_task", None))
