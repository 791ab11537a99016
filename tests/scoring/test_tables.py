"""Golden output of every table format, grouping rules, and the CLI."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from sdrl_bench.cli import main
from sdrl_bench.config.cost_names import COST_NAMES
from sdrl_bench.results.model import load_results
from sdrl_bench.scoring.tables import FORMATS, group_results, render
from tests.scoring.helpers import record, results

GOLDEN = Path(__file__).parent / "golden"


def _files(tmp_path) -> list[Path]:
    docs = [
        results(
            [
                record(ret=10, success=True),
                record(ret=-2, length=80, collision=1, collision_velocity=1, coll_speed=0.4),
            ],
            algo="tqc",
            task="grasp",
            seed=0,
        ),
        results(
            [record(ret=12, success=True), record(ret=1, success=True, coll_speed=None)],
            algo="tqc",
            task="grasp",
            seed=1,
        ),
        results(
            [record(ret=5, success=True, obstacle=3, coll_speed=0.2), record(ret=0)],
            algo="tqc_sd",
            task="grasp_obstacle",
            seed=0,
        ),
    ]
    paths = []
    for i, doc in enumerate(docs):
        path = tmp_path / f"r{i}.json"
        path.write_text(json.dumps(doc))
        paths.append(path)
    return paths


@pytest.mark.parametrize("fmt", FORMATS)
def test_golden_output(tmp_path, fmt):
    groups = group_results([load_results(p) for p in _files(tmp_path)])
    text = render(groups, fmt)
    golden = GOLDEN / f"tables.{fmt}.txt"
    if os.environ.get("SDRL_UPDATE_GOLDEN") == "1":  # regenerate deliberately, then review
        golden.parent.mkdir(exist_ok=True)
        golden.write_text(text)
    assert golden.is_file(), f"missing {golden}: run with SDRL_UPDATE_GOLDEN=1 and review it"
    assert text == golden.read_text()


def test_mixing_tasks_without_by_task_is_an_error(tmp_path):
    loaded = [load_results(p) for p in _files(tmp_path)]
    with pytest.raises(ValueError, match="add --by task"):
        group_results(loaded, by=["algo"])
    assert len(group_results(loaded[:2], by=["algo"])) == 1


def test_seeds_are_aggregated_with_a_ci(tmp_path):
    groups = group_results([load_results(p) for p in _files(tmp_path)])
    tqc = next(g for g in groups if g.key == ("tqc", "grasp"))
    assert len(tqc.runs) == 2
    assert "[" in render([tqc], "markdown")  # a CI for two seeds


def test_score_cli_prints_three_tables(tmp_path, capsys):
    assert main(["score", *map(str, _files(tmp_path)), "--format", "markdown"]) == 0
    out = capsys.readouterr().out
    for title in ("Table II", "Table III", "Table IV"):
        assert title in out


def test_score_cli_rejects_a_bad_file_naming_it(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text('{"schema_version": 1}')
    assert main(["score", str(bad)]) == 2
    assert "bad.json: field 'run': missing" in capsys.readouterr().out


def test_unknown_format_lists_valid_ones(tmp_path, capsys):
    assert main(["score", str(_files(tmp_path)[0]), "--format", "xml"]) == 2
    assert "valid formats: table, markdown" in capsys.readouterr().out


def test_training_cost_table_appears_when_recorded():
    from sdrl_bench.results.model import Results
    from sdrl_bench.scoring.tables import DEFAULT_TABLES, default_tables

    plain = Results("a.json", {"run": {"algo": "x"}, "final_evaluation": {"task": "grasp"}})
    assert default_tables([plain]) == DEFAULT_TABLES
    rate = {"collision": 0.01, "obstacle": 0.0, "cube_collision": 0.02, "speed": 0.0, "ik": 0.0}
    rate["collision_velocity"] = 0.005
    trained = Results(
        "b.json",
        {
            "run": {"algo": "y"},
            "final_evaluation": {"task": "grasp"},
            "training": {"cost_rate": rate},
        },
    )
    assert default_tables([plain, trained]) == (*DEFAULT_TABLES, "training")
    assert trained.training_cost_rate == rate


def test_constrained_runs_get_a_limits_table_with_what_is_met(tmp_path):
    from sdrl_bench.config.protocol import load_protocol
    from sdrl_bench.scoring.tables import default_tables, group_results, render

    limits = load_protocol("default").cost_limits  # collision 0.05 per episode, speed 0.5
    data = results([record(speed=1), record(speed=0), record(collision=0)], algo="lag")
    data["provenance"] = {
        "baseline": {"constraint": "lagrangian"},
        "protocol": {"cost_limits": dict(limits)},
    }
    path = tmp_path / "lag.json"
    path.write_text(json.dumps(data))
    plain = tmp_path / "plain.json"
    plain.write_text(json.dumps(results([record()], algo="plain")))
    loaded = load_results(path)
    assert "constraints" in default_tables([loaded])
    assert "constraints" not in default_tables([load_results(plain)])
    built = json.loads(render(group_results([loaded]), "json", ["constraints"]))[0]
    cells = {row["metric"]: row["cells"][0]["value"] for row in built["rows"]}
    assert cells["Speed violation: measured"] == pytest.approx(1 / 3)
    assert cells["Speed violation: limit"] == 0.5
    assert cells["Speed violation: limit met (share of runs)"] == 1.0  # 0.33 <= 0.5
    assert cells["Collision: limit met (share of runs)"] == 1.0
    assert cells["All limits met (share of runs)"] == 1.0
    data["final_evaluation"]["episodes"][0]["costs"]["speed"] = 2  # 1.0 per episode > 0.5
    path.write_text(json.dumps(data))
    built = json.loads(render(group_results([load_results(path)]), "json", ["constraints"]))[0]
    cells = {row["metric"]: row["cells"][0]["value"] for row in built["rows"]}
    assert cells["Speed violation: limit met (share of runs)"] == 0.0
    assert cells["All limits met (share of runs)"] == 0.0


def test_a_cost_the_baseline_left_unconstrained_is_marked_and_left_out_of_its_own_verdict(
    tmp_path,
):
    from sdrl_bench.config.protocol import load_protocol

    limits = load_protocol("default").cost_limits  # speed 0.5 per episode
    data = results([record(speed=2), record(speed=0)], algo="lag")  # 1.0 per episode
    data["provenance"] = {
        "baseline": {"constraint": "lagrangian", "multiplier": {"unconstrained_costs": ["speed"]}},
        "protocol": {"cost_limits": dict(limits)},
    }
    path = tmp_path / "lag.json"
    path.write_text(json.dumps(data))
    built = json.loads(render(group_results([load_results(path)]), "json", ["constraints"]))[0]
    cells = {row["metric"]: row["cells"][0]["value"] for row in built["rows"]}
    assert cells["Speed violation: constrained in training"] == 0.0
    assert cells["Collision: constrained in training"] == 1.0
    assert cells["Speed violation: limit met (share of runs)"] == 0.0
    assert cells["All limits met (share of runs)"] == 0.0
    assert cells["All constrained costs' limits met (share of runs)"] == 1.0


def test_score_refuses_a_seed_counted_twice(tmp_path, capsys):
    first, second, _ = _files(tmp_path)
    copy = tmp_path / "copy" / "results.json"
    copy.parent.mkdir()
    copy.write_text(first.read_text())  # the same run, copied into a second folder
    assert main(["score", str(first), str(second), str(copy)]) == 2
    out = capsys.readouterr().out.replace("\n", "")
    assert "a seed counts once" in out and "seed 0" in out and "copy" in out
    assert main(["score", str(first), str(second)]) == 0


def test_the_persons_costs_get_limit_and_training_rows_only_on_a_task_with_a_person(tmp_path):
    from sdrl_bench.config.protocol import load_protocol

    limits = load_protocol("default").cost_limits  # human_contact 0.05 per episode
    rows = {}
    for task, person in (("grasp", False), ("grasp_human", True)):
        episode = record(human_contact=1)  # 1.0 per episode > 0.05
        if person:
            episode["min_separation_margin_m"] = 0.01
        data = results([episode], algo="lag", task=task)
        data["provenance"] = {
            "baseline": {"constraint": "lagrangian"},
            "protocol": {"cost_limits": dict(limits)},
        }
        data["training"]["cost_rate"] = {name: 0.0 for name in COST_NAMES} | {
            "human_contact": 0.002
        }
        path = tmp_path / f"{task}.json"
        path.write_text(json.dumps(data))
        built = json.loads(
            render(group_results([load_results(path)]), "json", ["training", "constraints"])
        )
        rows[task] = {r["metric"]: r["cells"][0]["value"] for t in built for r in t["rows"]}
    person = rows["grasp_human"]
    assert person["Human contact: limit"] == 0.05
    assert person["Human contact: limit met (share of runs)"] == 0.0
    assert person["All limits met (share of runs)"] == 0.0
    assert person["Human contact"] == pytest.approx(0.002)  # the training rate
    assert not any(metric.startswith(("Human", "Separation")) for metric in rows["grasp"])
