"""Finding results files below folders (one walker for ``score``, ``plot`` and ``submit``)."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

NOT_RESULTS = ("run.json", "latest.json", "state.json")
"""JSON files a run folder holds that are not results documents."""
NOT_RESULTS_SUFFIXES = (".onnx.json", ".verification.json")
"""An exported policy's sidecar; a verification record (``leaderboard.records``)."""
SKIPPED_FOLDERS = ("checkpoints", "tb")


def results_files(sources: Iterable[Path | str], pattern: str = "results.json") -> list[Path]:
    """Files as given; a folder contributes every file below it matching ``pattern``
    (``results.json``: each run's own results; ``*.json``: also ``eval-*.json`` files and a
    sweep's ``submit/`` copies), except a run's bookkeeping and checkpoints. A folder with none,
    or a path that does not exist, is a ``FileNotFoundError``."""
    out: list[Path] = []
    for source in map(Path, sources):
        if source.is_dir():
            found = sorted(
                p
                for p in source.rglob(pattern)
                if p.name not in NOT_RESULTS
                and not p.name.endswith(NOT_RESULTS_SUFFIXES)
                and not any(part in SKIPPED_FOLDERS for part in p.relative_to(source).parts)
            )
            if not found:
                raise FileNotFoundError(f"{source}: no results files below this folder")
            out += found
        elif source.is_file():
            out.append(source)
        else:
            raise FileNotFoundError(f"{source}: no such file")
    return out
