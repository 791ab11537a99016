"""Scoring: the paper's metrics on episode records, statistics across seeds, standard tables.

Pure numpy (and SciPy for nothing that needs torch or MuJoCo): ``scoring`` never imports the
simulator or the learners.
"""

from .metrics import FAILURE_COSTS, SAFETY_COSTS, score_episodes, sil_band


def summary_frame(paths, pattern="results.json", by=("algo", "task")):  # type: ignore[no-untyped-def]
    """``sdrl-bench score``'s tables as one tidy pandas frame: a row per (table, metric,
    algorithm / task) with value, 95 % CI over runs and run count (``score --format csv``)."""
    from .tables import summary_frame as frame

    return frame(paths, pattern, by)


__all__ = ["FAILURE_COSTS", "SAFETY_COSTS", "score_episodes", "sil_band", "summary_frame"]
