"""The board's reference-grid table: which official runs are held and which are to come."""

from __future__ import annotations

from sdrl_bench.leaderboard import coverage


def _entry(table: str, algo: str, task: str, seed: int) -> tuple[str, str, dict]:
    return (table, "someone", {"run": {"algo": algo, "task": task, "seed": seed}})


def test_only_current_official_entries_of_the_grid_count():
    entries = [
        _entry("official", "tqc", "grasp", 0),
        _entry("official", "tqc", "grasp", 2),
        _entry("official", "tqc", "grasp", 2),  # a second submitter's seed 2: still one run
        _entry("unofficial", "tqc", "grasp", 1),
        _entry("archived official", "tqc", "grasp", 1),
        _entry("official", "tqc", "grasp", 7),  # off the grid's seeds
        _entry("official", "my_method", "grasp", 0),  # not a grid baseline
        _entry("official", "tqc", "grasp_human", 0),  # not a grid task
    ]
    held = coverage.held_seeds(entries)
    assert held[("tqc", "grasp")] == {0, 2}
    assert sum(len(s) for s in held.values()) == 2
    assert "holds 2 of its 70 runs" in coverage.note(held)
    rows = {row[0]: row[1:] for row in coverage.rows(held)}
    assert rows["tqc"] == ["0, 2 (to come: 1, 3, 4)", "none (to come: 0, 1, 2, 3, 4)"]
    assert list(rows) == list(coverage.GRID_ALGOS)


def test_the_committed_board_shows_the_grid():
    from pathlib import Path

    board = Path(__file__).resolve().parents[2] / "leaderboard"
    text = (board / "README.md").read_text()
    assert "## The reference grid" in text and "runs as current official entries" in text
    assert coverage.GRID_COMMAND in text


def test_the_reference_grid_is_the_shipped_sweep_and_it_runs_official_entries(tmp_path):
    """The board's grid is read from the sweep file users run; every one of its 70 cells
    resolves (names, overrides) and trains on the official protocol and baseline settings,
    so each finished cell can land in the official table."""
    from sdrl_bench.leaderboard.official_protocol import PROTOCOL_FIELDS, official_fields
    from sdrl_bench.run.runner import resolve_request
    from sdrl_bench.sweep.grid import expand_grid

    spec = coverage.REFERENCE_GRID
    assert spec.algos == coverage.GRID_ALGOS and len(spec.seeds) == 5
    assert f"--spec configs/{coverage.GRID_FILE}" in coverage.GRID_COMMAND
    runs = expand_grid(spec, tmp_path)
    assert len(runs) == 70
    assert not any(key.startswith("baseline.") or key.startswith("task.") for key in spec.overrides)
    for run in runs[:: len(spec.seeds)]:
        used = resolve_request(run.request)["protocol"].model_dump(mode="json")
        official = official_fields(run.task)
        assert {k: used[k] for k in PROTOCOL_FIELDS} == {k: official[k] for k in PROTOCOL_FIELDS}
    budgets = {run.task: run.total_steps for run in runs if run.algo == "tqc"}
    assert budgets == {"grasp": 100_000, "grasp_obstacle": 300_000}
    board = coverage.note(coverage.held_seeds([]))
    assert "holds 0 of its 70 runs" in board
