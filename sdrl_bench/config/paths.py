"""Where the shipped declarative data (task specs, baselines, run protocols) lives.

In an installed wheel it is package data under ``sdrl_bench/_data/``; in a source checkout it
is the repository's top-level folders of the same names.
"""

from __future__ import annotations

from pathlib import Path

DATA_KINDS = ("tasks", "baselines", "configs")


def data_dir(kind: str) -> Path:
    if kind not in DATA_KINDS:
        raise ValueError(f"unknown data kind {kind!r}; valid: {', '.join(DATA_KINDS)}")
    package = Path(__file__).resolve().parents[1]  # sdrl_bench/
    packaged = package / "_data" / kind
    if packaged.is_dir():
        return packaged
    return package.parent / kind


def repo_root() -> Path | None:
    """The source checkout holding this package, if it is one (for the git commit)."""
    root = Path(__file__).resolve().parents[2]
    return root if (root / ".git").exists() else None
