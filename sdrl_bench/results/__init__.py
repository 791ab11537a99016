"""Layer 3, the results document: one model that writes, reads and validates ``results.json``
and emits its JSON Schema. Pure Python (pydantic): the scorer and the leaderboard read results
through it without MuJoCo or torch.
"""


def episodes_frame(paths, pattern="results.json"):  # type: ignore[no-untyped-def]
    """One row per final-evaluation episode (see ``results.frames``)."""
    from .frames import episodes_frame as frame

    return frame(paths, pattern)


def curves_frame(paths, pattern="results.json"):  # type: ignore[no-untyped-def]
    """One row per periodic evaluation of each run (see ``results.frames``)."""
    from .frames import curves_frame as frame

    return frame(paths, pattern)


def summary_frame(paths, pattern="results.json", by=("algo", "task")):  # type: ignore[no-untyped-def]
    """``sdrl-bench score``'s tables as one tidy frame: a row per (table, metric, algorithm /
    task) with value, 95 % CI over runs and run count; ``score --format csv`` writes it."""
    from sdrl_bench.scoring.tables import summary_frame as frame

    from .files import results_files

    return frame(results_files(paths, pattern), by)


def board_frame(board="leaderboard", task=None):  # type: ignore[no-untyped-def]
    """The leaderboard's ranked tables, a row per entry (``leaderboard --format csv``)."""
    from pathlib import Path

    from sdrl_bench.leaderboard.render import board_frame as frame

    return frame(Path(board), task)


__all__ = ["board_frame", "curves_frame", "episodes_frame", "summary_frame"]
