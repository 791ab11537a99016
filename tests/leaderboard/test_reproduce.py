"""``sdrl-bench reproduce``: an entry's retrain recipe repeats its training bit for bit."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

from sdrl_bench.algos import registry
from sdrl_bench.cli import main
from sdrl_bench.config.files import read_json
from sdrl_bench.leaderboard.reproduce import compare_first_evaluation, find_entry, recipe
from sdrl_bench.run.runner import run
from tests.run.test_runner import request

BOARD = Path(__file__).resolve().parents[2] / "leaderboard"


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    """A short tqc run with unofficial (smaller) learner settings and a fast protocol."""
    out = tmp_path_factory.mktemp("entry") / "run"
    return read_json(run(request("tqc", steps=150), out))


def test_the_recipe_of_a_current_entry_retrains_its_first_evaluation_bit_for_bit(
    small_run, tmp_path
):
    steps = recipe(small_run, "entry.json")
    assert steps.current and steps.version == registry.family("tqc").version
    # The smaller learner and the fast protocol are set explicitly, as are threads and matmul.
    command = " ".join(steps.run_args)
    assert "baseline.hyperparameters.batch_size=32" in command
    assert "protocol.eval_episodes=1" in command and "protocol.torch_threads=1" in command
    assert f"baseline.hyperparameters.matmul={small_run['provenance']['learner']['matmul']}" in (
        command
    )
    out = tmp_path / "again"
    assert main([*steps.run_args, "--out", str(out)]) == 0
    same, detail = compare_first_evaluation(small_run, read_json(out / "results.json"))
    assert same, detail


def test_a_changed_first_evaluation_is_named():
    entry = {"curve": [{"env_steps": 150, "episodes": [{"return": 1.0}], "training_cost": {}}]}
    other = copy.deepcopy(entry)
    other["curve"][0]["episodes"][0]["return"] = 1.5
    same, detail = compare_first_evaluation(entry, other)
    assert not same and "episode 0 at step 150 differs in return" in detail
    other = copy.deepcopy(entry)
    other["curve"][0]["training_cost"] = {"speed": 1}
    assert not compare_first_evaluation(entry, other)[0]


def test_an_unversioned_entry_is_retrained_from_its_recorded_commit():
    path = find_entry("grasp/tqc/seed0", BOARD)
    data = json.loads(path.read_text())
    steps = recipe(data, str(path))
    assert steps.version == registry.UNVERSIONED and not steps.current
    text = "\n".join(steps.lines("runs/x"))
    assert f"git worktree add ../sdrl-bench-{steps.commit[:12]} {steps.commit}" in text
    assert "protocol.eval_episodes=3" in text  # the protocol then, set explicitly
    with pytest.raises(ValueError, match="not this checkout's"):
        from sdrl_bench.cli.board import cmd_reproduce

        class Args:
            entry, leaderboard, out, run, first_evaluation = (
                str(path),
                str(BOARD),
                None,
                True,
                False,
            )

        cmd_reproduce(Args())


def test_a_recipe_retrains_at_the_budget_its_entry_trained_for():
    """grasp_obstacle's budget is now 300k: an entry of the old 100k budget is retrained at
    100k (set explicitly), one of the new budget needs no setting."""
    from tests.leaderboard.fixtures import official_doc

    old = recipe(official_doc(task="grasp_obstacle", env_steps=100_000), "old.json")
    assert "protocol.total_env_steps=100000" in old.command("runs/x")
    new = recipe(official_doc(task="grasp_obstacle"), "new.json")
    assert "total_env_steps" not in new.command("runs/x")


def test_a_recipe_sets_a_bar_only_setting_only_where_the_task_has_a_bar():
    """An entry trained before the demonstrator cleared the bar on its path only: on
    grasp_obstacle its recipe switches that back off; on grasp the setting does nothing."""
    from tests.leaderboard.fixtures import official_doc

    def old_entry(task: str) -> dict:
        doc = official_doc(algo="tqc_shield_demo", task=task)
        doc["provenance"]["baseline"]["demonstrations"].pop("bar_path_clearance_m")
        return doc

    setting = "baseline.demonstrations.bar_path_clearance_m=null"
    assert setting in recipe(old_entry("grasp_obstacle"), "old.json").command("runs/x")
    assert "bar_path_clearance_m" not in recipe(old_entry("grasp"), "old.json").command("runs/x")


def test_an_unknown_entry_lists_where_the_algo_has_entries(capsys):
    assert main(["reproduce", "grasp/tqc/seed99"]) == 2
    err = capsys.readouterr().out
    assert "no entry on" in err and "grasp/tqc" in err
    assert main(["reproduce", "tqc"]) == 2
    assert "TASK/ALGO/seedN" in capsys.readouterr().out


def test_a_recipe_switches_off_the_demonstrations_an_older_entry_trained_without():
    """grasp_obstacle's protocol now gives tqc demonstrations: a current-version entry written
    before then is retrained without them (set explicitly); a new one needs no setting."""
    from tests.leaderboard.fixtures import official_doc

    def entry(with_field: bool) -> dict:
        doc = official_doc(task="grasp_obstacle")
        doc["provenance"]["learner"] = {"family": "tqc", "version": registry.family("tqc").version}
        if not with_field:
            del doc["provenance"]["protocol"]["demonstrations"]
        return doc

    assert "protocol.demonstrations=null" in recipe(entry(False), "old.json").command("runs/x")
    assert "demonstrations" not in recipe(entry(True), "new.json").command("runs/x")
