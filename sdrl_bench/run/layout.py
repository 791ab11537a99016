"""Where runs live: the default run folder of a (task, baseline, seed) and where a run folder
keeps its checkpoints (the folder's contents are described in ``runner``).

Kept apart from ``runner`` so that readers of a run folder (``sdrl-bench curve``) find the
newest checkpoint without importing SB3 and torch (about 2 s).
"""

from __future__ import annotations

from pathlib import Path

from sdrl_bench.config.files import read_json

CHECKPOINT_PREFIX = "step_"
LATEST_POINTER = "latest.json"
"""In the checkpoints folder: ``{"dir": NAME, "num_timesteps": N}`` of the newest checkpoint."""


def run_key(task: str, algo: str, seed: int) -> str:
    """``TASK/ALGO/seedS``: a run's name in sweeps and its folder under a runs root."""
    return f"{task}/{algo}/seed{seed}"


def default_run_dir(root: Path, task: str, algo: str, seed: int) -> Path:
    return Path(root) / run_key(task, algo, seed)


def flat_name(task: str, algo: str, seed: int) -> str:
    """``TASK__ALGO__seedS``: the same name as one file name (logs, submission copies)."""
    return run_key(task, algo, seed).replace("/", "__")


def checkpoint_name(env_steps: int) -> str:
    """``step_000005000``: a checkpoint folder's name says its env steps."""
    return f"{CHECKPOINT_PREFIX}{env_steps:09d}"


def checkpoint_steps(checkpoint: Path | str) -> int:
    """The env steps of a checkpoint folder, read from its name; ``ValueError`` if it is not
    one."""
    name = Path(checkpoint).name
    digits = name.removeprefix(CHECKPOINT_PREFIX)
    if digits == name or not digits.isdigit():
        raise ValueError(f"{checkpoint} is not a checkpoint folder name ({CHECKPOINT_PREFIX}N)")
    return int(digits)


def latest_pointer(run_dir: Path) -> Path:
    return checkpoints_dir(run_dir) / LATEST_POINTER


def checkpoints_dir(run_dir: Path) -> Path:
    return run_dir / "checkpoints"


def latest_checkpoint(run_dir: Path) -> Path | None:
    """The newest complete checkpoint folder (``checkpoints/latest.json`` points at it and its
    ``state.json`` exists), or None before the first."""
    pointer = latest_pointer(run_dir)
    if not pointer.is_file():
        return None
    path = checkpoints_dir(run_dir) / read_json(pointer)["dir"]
    return path if (path / "state.json").is_file() else None
