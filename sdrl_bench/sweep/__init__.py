"""Sweeps: an algorithms x tasks x seeds grid of runs, on a local process pool or on Ray."""

from .grid import GridRun, SweepSpec, expand_grid, parse_seeds
from .scheduler import SweepResult, run_sweep

__all__ = ["GridRun", "SweepResult", "SweepSpec", "expand_grid", "parse_seeds", "run_sweep"]
