"""Scoring: the paper's metrics on episode records, statistics across seeds, standard tables.

Pure numpy (and SciPy for nothing that needs torch or MuJoCo): ``scoring`` never imports the
simulator or the learners.
"""

from .metrics import FAILURE_COSTS, SAFETY_COSTS, score_episodes, sil_band
from .tables import summary_frame

__all__ = ["FAILURE_COSTS", "SAFETY_COSTS", "score_episodes", "sil_band", "summary_frame"]
