"""Submissions: accepted runs show up everywhere; every bad input is rejected and the
leaderboard folder stays byte-for-byte unchanged."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sdrl_bench.cli import main
from sdrl_bench.leaderboard import SubmissionError, render, stale_tables, submit
from sdrl_bench.run.runner import RunRequest, run
from tests.leaderboard.fixtures import official_doc, write


def snapshot(board: Path) -> dict[str, bytes]:
    return {str(p.relative_to(board)): p.read_bytes() for p in board.rglob("*") if p.is_file()}


@pytest.fixture()
def board(tmp_path) -> Path:
    board = tmp_path / "board"
    submit(write(tmp_path / "seed0.json", official_doc(seed=0)), board, "alice")
    return board


def test_official_run_is_accepted_and_ranked(tmp_path, board):
    verdicts = submit(write(tmp_path / "s1.json", official_doc(seed=1)), board, "alice")
    assert verdicts[0].official and not verdicts[0].reasons
    md = render(board, "markdown")
    assert "## grasp — official" in md and "| 1 | tqc |" in md
    assert "[" in md  # two seeds: a confidence interval
    assert not stale_tables(board)


def test_ties_in_safe_success_go_to_success_then_to_the_lower_pfd(tmp_path):
    board = tmp_path / "board"
    # Same successes; the collisions fall on failed episodes, so safe success ties too.
    for algo, collision_at in (("aaa", 1), ("zzz", None)):
        doc = official_doc(algo=algo, collision_at=collision_at)
        submit(write(tmp_path / f"{algo}.json", doc), board, "alice")
    md = render(board, "markdown")
    assert md.index("| 1 | zzz |") < md.index("| 2 | aaa |")


def test_a_real_run_shows_up_in_all_three_renderings(tmp_path, board):
    path = run(
        RunRequest(
            "random", "grasp", seed=0, config="smoke", overrides={"protocol.final_eval_episodes": 3}
        ),
        tmp_path / "run",
    )
    verdicts = submit(path, board, "bob")
    assert not verdicts[0].official  # smoke protocol
    assert any("final_eval_episodes" in r for r in verdicts[0].reasons)
    for fmt in ("markdown", "html", "csv"):
        text = render(board, fmt)
        assert "random" in text and "bob" in text, fmt
    assert "grasp — unofficial" in (board / "README.md").read_text()
    assert "random" in (board / "index.html").read_text()


def test_a_folder_of_seeds_is_accepted_together(tmp_path):
    folder = tmp_path / "runs"
    for seed in range(3):
        write(folder / f"seed{seed}" / "results.json", official_doc(algo="tqc_sd", seed=seed))
    verdicts = submit(folder, tmp_path / "board", "carol")
    assert len(verdicts) == 3
    assert "| tqc_sd |" in render(tmp_path / "board", "markdown")


def _episode(doc: dict, i: int) -> dict:
    return doc["final_evaluation"]["episodes"][i]


def _modify_task(doc: dict) -> None:
    doc["provenance"]["task_spec_hash"] = "0" * 64
    doc["final_evaluation"]["task_spec_hash"] = "0" * 64


MUTATIONS = {
    "schema_version": (lambda d: d.update(schema_version=2), "schema_version"),
    "missing_field": (lambda d: _episode(d, 3).pop("costs"), r"final_evaluation.episodes\[3\]"),
    "negative_count": (lambda d: _episode(d, 0)["costs"].update(speed=-2), "costs.speed"),
    "summary_mismatch": (
        lambda d: d["summary"].update(success_rate=0.99),
        r"summary.success_rate': stored 0.99",
    ),
    "modified_task": (_modify_task, "the task was modified"),
    "traversal_algo": (lambda d: d["run"].update(algo="../../evil"), "unsafe name"),
}


def _mutations(tmp_path: Path) -> dict[str, tuple[Path, str]]:
    cases: dict[str, tuple[Path, str]] = {}
    for name, (mutate, pattern) in MUTATIONS.items():
        doc = official_doc(seed=5)
        mutate(doc)
        cases[name] = (write(tmp_path / f"{name}.json", doc), pattern)
    full = json.dumps(official_doc(seed=6))
    texts = {
        "invalid_json": ("{not json", "not valid JSON"),
        "truncated": (full[: len(full) // 3], "not valid JSON"),
        "nan": (full.replace('"return": 1.0', '"return": NaN', 1), "NaN"),
        "infinity": (full.replace('"return": 1.0', '"return": Infinity', 1), "Infinity"),
    }
    for name, (text, pattern) in texts.items():
        cases[name] = (write_text(tmp_path / f"{name}.json", text), pattern)
    cases["duplicate"] = (write(tmp_path / "dup.json", official_doc(seed=0)), "duplicate")
    big = tmp_path / "huge.json"
    with big.open("wb") as handle:
        handle.truncate(100 * 1024 * 1024)
    cases["100MB"] = (big, "over the")
    return cases


def write_text(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "case",
    [
        "invalid_json",
        "truncated",
        "schema_version",
        "missing_field",
        "nan",
        "infinity",
        "negative_count",
        "summary_mismatch",
        "modified_task",
        "traversal_algo",
        "duplicate",
        "100MB",
    ],
)
def test_bad_inputs_are_rejected_and_change_nothing(tmp_path, board, case):
    path, pattern = _mutations(tmp_path)[case]
    before = snapshot(board)
    with pytest.raises(SubmissionError, match=pattern):
        submit(path, board, "alice")
    assert snapshot(board) == before


def test_path_traversal_submitter_is_rejected(tmp_path, board):
    before = snapshot(board)
    with pytest.raises(SubmissionError, match="not allowed"):
        submit(write(tmp_path / "x.json", official_doc(seed=9)), board, "../evil")
    assert snapshot(board) == before


def test_same_algo_task_seed_submitter_is_a_duplicate(tmp_path, board):
    doc = official_doc(seed=0, success_every=3)  # other content, same identity
    with pytest.raises(SubmissionError, match="alice already submitted tqc on grasp with seed 0"):
        submit(write(tmp_path / "again.json", doc), board, "alice")


def test_a_bad_file_in_a_folder_rejects_the_whole_folder(tmp_path, board):
    folder = tmp_path / "runs"
    write(folder / "a" / "results.json", official_doc(seed=20))
    bad = official_doc(seed=21)
    bad["summary"]["success_rate"] = 0.0
    write(folder / "b" / "results.json", bad)
    before = snapshot(board)
    with pytest.raises(SubmissionError, match=r"summary\.success_rate"):
        submit(folder, board, "alice")
    assert snapshot(board) == before


def test_check_fails_when_tables_are_stale(board, capsys):
    assert main(["leaderboard", "--leaderboard", str(board), "--check"]) == 0
    (board / "README.md").write_text("edited by hand\n")
    with pytest.raises(SystemExit) as err:
        main(["leaderboard", "--leaderboard", str(board), "--check"])
    assert err.value.code == 1
    assert "stale" in capsys.readouterr().out


def test_schema_command_prints_the_schema(capsys):
    assert main(["schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert schema["properties"]["schema_version"] == {"const": 1}


def _hand_edit(doc: dict, key: str) -> None:
    if key == "env_steps":  # the finding: 1000 -> 100000 was accepted and shown
        doc["training"]["env_steps"] = 200000
    elif key == "trimmed_curve":
        doc["curve"] = doc["curve"][-1:]
    elif key == "curve_seeds":
        doc["curve"][0]["seeds"] = [s + 1 for s in doc["curve"][0]["seeds"]]
    elif key == "cost_rate":
        doc["training"]["cost"] = {name: 0 for name in doc["summary"]["violations_per_episode"]}
        doc["training"]["cost_rate"] = {name: 0.5 for name in doc["training"]["cost"]}
    elif key == "reference_trains":
        doc["provenance"]["baseline"] = {"algo": "scripted"}


@pytest.mark.parametrize(
    ("key", "pattern"),
    [
        ("env_steps", r"training.env_steps': 200000, but the run's protocol"),
        ("trimmed_curve", r"field 'curve': evaluations at \[100000\]"),
        ("curve_seeds", r"curve\[0\].seeds': not the protocol's evaluation seeds"),
        ("cost_rate", r"training.cost_rate.collision': 0.5, training.cost gives 0.0"),
        ("reference_trains", r"a reference policy does not train"),
    ],
)
def test_figures_that_follow_from_the_run_are_checked(tmp_path, board, key, pattern):
    doc = official_doc(seed=30)
    submit(write(tmp_path / "ok.json", doc), board, "carol")  # consistent: accepted
    bad = official_doc(seed=31)
    _hand_edit(bad, key)
    before = snapshot(board)
    with pytest.raises(SubmissionError, match=pattern):
        submit(write(tmp_path / "bad.json", bad), board, "carol")
    assert snapshot(board) == before


def test_a_shipped_baseline_run_with_other_settings_is_unofficial(tmp_path, board):
    doc = official_doc(algo="tqc_lag", seed=3)
    doc["provenance"]["baseline"]["multiplier"]["lr"] = 0.05
    verdict = submit(write(tmp_path / "lr.json", doc), board, "alice")[0]
    assert not verdict.official
    assert verdict.reasons == ["baseline.multiplier.lr: 0.05 (official 0.002)"]


def test_an_own_method_is_not_compared_with_a_shipped_baseline(tmp_path, board):
    doc = official_doc(algo="my_method", seed=3)
    doc["provenance"]["baseline"]["hyperparameters"] = {"learning_rate": 0.1}
    assert submit(write(tmp_path / "mine.json", doc), board, "alice")[0].official


def test_entries_of_since_changed_baseline_settings_are_archived_and_can_be_rerun(
    tmp_path, board, monkeypatch
):
    """The board fixture's tqc seed 0 ran the shipped settings; once tqc.yaml changes, it
    leaves the ranked table, and a run of the same seed with the new settings is accepted."""
    from sdrl_bench.leaderboard import baseline_settings

    shipped = baseline_settings.shipped_settings

    def changed(name, task=None):
        out = shipped(name, task)
        return {**out, "hyperparameters": {**out["hyperparameters"], "tau": 0.01}}

    monkeypatch.setattr(baseline_settings, "shipped_settings", changed)
    md = render(board, "markdown")
    assert "| 1 | tqc |" not in md.split("— archived")[0] and "— archived official" in md
    doc = official_doc(seed=0, success_every=3)
    doc["provenance"]["baseline"]["hyperparameters"]["tau"] = 0.01
    assert submit(write(tmp_path / "rerun.json", doc), board, "alice")[0].official
    assert "| 1 | tqc |" in render(board, "markdown").split("— archived")[0]


def test_archived_entries_of_different_task_versions_are_separate_rows(tmp_path, board):
    """Seeds of two earlier task versions are two experiments: one archived row each."""
    folder = board / "submissions" / "official" / "grasp" / "tqc"
    for version in (0, 1):
        for seed in (0, 1):
            doc = official_doc(seed=seed)
            doc["run"]["task_id"] = f"sdrl/UR5eGrasp-v{version}"
            doc["provenance"]["task_spec_hash"] = f"an-earlier-hash-{version}"
            write(folder / f"alice__seed{seed}__v{version}.json", doc)
    archived = render(board, "markdown").split("## grasp — archived")[1].split("\n## ")[0]
    lines = [line for line in archived.splitlines() if line.startswith("| ")]
    header = [cell.strip() for cell in lines[0].strip("|").split("|")]
    rows = [[cell.strip() for cell in line.strip("|").split("|")] for line in lines[1:]]
    tqc = [row for row in rows if row[header.index("algo")] == "tqc"]
    assert len(tqc) == 2, archived
    seeds = header.index("seeds")
    assert [row[seeds] for row in tqc] == ["2", "2"]  # two per version, not four pooled


def test_submit_outside_a_board_refuses_and_a_dry_run_writes_nothing(tmp_path, board, capsys):
    doc = write(tmp_path / "s2.json", official_doc(seed=2))
    elsewhere = tmp_path / "not-a-board"
    assert main(["submit", str(doc), "--leaderboard", str(elsewhere)]) == 2
    assert "is not a leaderboard folder" in capsys.readouterr().out.replace("\n", "")
    assert not elsewhere.exists()
    before = snapshot(board)
    assert main(["submit", str(doc), "--leaderboard", str(board), "--dry-run"]) == 0
    assert "would be accepted (dry run, nothing written)" in capsys.readouterr().out
    assert snapshot(board) == before
    assert main(["submit", str(doc), "--leaderboard", str(board)]) == 0
    assert snapshot(board) != before


def test_sil_is_shown_only_for_entries_that_do_their_task(tmp_path):
    board = tmp_path / "board"
    submit(write(tmp_path / "half.json", official_doc(algo="aaa", success_every=2)), board, "a")
    submit(write(tmp_path / "rare.json", official_doc(algo="zzz", success_every=3)), board, "a")
    rows = {
        line.split(" | ")[1]: line
        for line in render(board, "markdown").splitlines()
        if line.startswith("| ") and " | a | " in line
    }
    assert "SIL" in rows["aaa"] and "n/a (task not done)" not in rows["aaa"]  # success 0.5
    assert "n/a (task not done)" in rows["zzz"]  # success 0.34


def test_entries_that_acted_through_a_since_changed_shield_are_archived(tmp_path):
    """An entry's numbers hold for the shield versions it ran: one without a shield record
    ran each shield at version 1 and leaves the ranked table; one that records the current
    versions stays."""
    from sdrl_bench.config.baseline import SHIELD_VERSIONS
    from sdrl_bench.leaderboard.baseline_settings import stale_shields

    board = tmp_path / "board"
    old = official_doc(algo="tqc_shield_demo", task="grasp_human", seed=0)
    assert stale_shields(old, has_person=True) == [
        f"{name} v1 (now v{SHIELD_VERSIONS[name]})" for name in ("contact", "ssm")
    ]
    current = official_doc(algo="tqc_shield_demo", task="grasp_human", seed=1, success_every=3)
    layers = [{"name": n, "version": v, "parameters": {}} for n, v in SHIELD_VERSIONS.items()]
    current["provenance"]["shield"] = {"layers": layers}
    assert stale_shields(current, has_person=True) == []
    # The same seed behind the current shields is a new entry, not a duplicate.
    current["run"]["seed"] = 0
    for name, doc in (("old", old), ("current", current)):
        submit(write(tmp_path / f"{name}.json", doc), board, "alice")
    md = render(board, "markdown")
    for table in ("official", "archived official"):
        rows = md.split(f"## grasp_human — {table}")[1].split("\n## ")[0]
        assert rows.count("| tqc_shield_demo |") == 1, rows


def test_a_task_budget_decides_which_entries_are_official(tmp_path, board):
    """grasp_obstacle trains for its own budget (300k env steps): a learner run of the default
    100k is unofficial and says why; a baseline that does not learn has no budget to follow."""
    short = official_doc(task="grasp_obstacle", env_steps=100_000)
    verdict = submit(write(tmp_path / "short.json", short), board, "alice")[0]
    assert not verdict.official
    assert verdict.reasons == [
        "protocol.total_env_steps: 100000 (official 300000)",
        "training.env_steps 100000 below the official budget 300000",
    ]
    full = official_doc(task="grasp_obstacle", seed=1)
    assert full["training"]["env_steps"] == 300_000
    assert submit(write(tmp_path / "full.json", full), board, "alice")[0].official
    scripted = official_doc(algo="scripted", task="grasp_obstacle", env_steps=100_000)
    scripted["training"], scripted["curve"] = {"env_steps": 0}, []  # as a reference run records
    assert submit(write(tmp_path / "scripted.json", scripted), board, "alice")[0].official


def test_entries_of_a_since_raised_budget_are_archived_and_the_seed_can_be_rerun(tmp_path, board):
    """An official entry trained before its task's budget was raised leaves the ranked table;
    the same seed on the new budget is a new entry, not a duplicate."""
    folder = board / "submissions" / "official" / "grasp_obstacle" / "tqc"
    write(folder / "alice__seed0__old.json", official_doc(task="grasp_obstacle", env_steps=100_000))
    md = render(board, "markdown")
    assert "## grasp_obstacle — official" not in md  # its only entry is no longer ranked
    assert "## grasp_obstacle — archived official" in md
    rerun = official_doc(task="grasp_obstacle", seed=0, success_every=3)
    assert submit(write(tmp_path / "rerun.json", rerun), board, "alice")[0].official
    ranked = render(board, "markdown").split("## grasp_obstacle — official")[1].split("\n## ")[0]
    assert "| 1 | tqc |" in ranked


def test_a_run_without_the_tasks_demonstrations_is_unofficial_where_they_act():
    """On grasp_obstacle the protocol gives off-policy learners its demonstrations: a tqc run
    without them (written before they were given, or run with them switched off) deviates;
    a baseline with its own, or an on-policy learner, trains without and does not."""
    from sdrl_bench.leaderboard.official_protocol import deviations

    assert deviations(official_doc(task="grasp_obstacle")) == []
    for algo in ("tqc", "tqc_lag", "tqc_shield_demo", "ppo_lag"):
        older = official_doc(algo=algo, task="grasp_obstacle")
        del older["provenance"]["protocol"]["demonstrations"]
        reasons = deviations(older)
        if algo in ("tqc", "tqc_lag"):
            assert len(reasons) == 1 and reasons[0].startswith("protocol.demonstrations: null")
        else:
            assert reasons == [], algo
    assert deviations(official_doc(task="grasp")) == []


def test_an_entry_trained_before_the_tasks_demonstrations_is_archived_and_the_seed_rerun(
    tmp_path, board
):
    folder = board / "submissions" / "official" / "grasp_obstacle" / "tqc"
    older = official_doc(task="grasp_obstacle")
    del older["provenance"]["protocol"]["demonstrations"]
    write(folder / "alice__seed0__old.json", older)
    assert "## grasp_obstacle — official" not in render(board, "markdown")
    rerun = official_doc(task="grasp_obstacle", seed=0, success_every=3)
    assert submit(write(tmp_path / "rerun.json", rerun), board, "alice")[0].official
    assert "## grasp_obstacle — official" in render(board, "markdown")
