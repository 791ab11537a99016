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
    assert "holds 2 of its 42 runs" in coverage.note(held)
    rows = {row[0]: row[1:] for row in coverage.rows(held)}
    assert rows["tqc"] == ["0, 2 (to come: 1)", "none (to come: 0, 1, 2)"]
    assert list(rows) == list(coverage.GRID_ALGOS)


def test_the_committed_board_shows_the_grid():
    from pathlib import Path

    board = Path(__file__).resolve().parents[2] / "leaderboard"
    text = (board / "README.md").read_text()
    assert "## The reference grid" in text and "runs as current official entries" in text
