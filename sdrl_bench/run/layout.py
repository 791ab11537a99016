"""Where a run folder keeps its checkpoints (the layout is described in ``runner``).

Kept apart from ``runner`` so that readers of a run folder (``sdrl-bench curve``) find the
newest checkpoint without importing SB3 and torch (about 2 s).
"""

from __future__ import annotations

from pathlib import Path

from sdrl_bench.config.files import read_json

LATEST_POINTER = "latest.json"
"""In the checkpoints folder: ``{"dir": NAME, "num_timesteps": N}`` of the newest checkpoint."""


def checkpoints_dir(run_dir: Path) -> Path:
    return run_dir / "checkpoints"


def latest_checkpoint(run_dir: Path) -> Path | None:
    """The newest complete checkpoint folder (``checkpoints/latest.json`` points at it and its
    ``state.json`` exists), or None before the first."""
    root = checkpoints_dir(run_dir)
    pointer = root / LATEST_POINTER
    if not pointer.is_file():
        return None
    path = root / read_json(pointer)["dir"]
    return path if (path / "state.json").is_file() else None
