"""A sweep file (``configs/sweeps/*.yaml``): an algorithms x tasks x seeds grid of runs.

Declarative and light (no learner imports), so that the leaderboard can read the shipped
reference grid from the same file ``sdrl-bench sweep --spec`` runs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from sdrl_bench.config.loading import load_strict


class SweepSpec(BaseModel):
    """A sweep file (``configs/sweeps/*.yaml``); the CLI flags fill the same fields."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    algos: tuple[str, ...] = Field(min_length=1)
    tasks: tuple[str, ...] = Field(min_length=1)
    seeds: tuple[int, ...] = Field(min_length=1)
    config: str = "default"
    steps: int | None = None
    overrides: dict[str, Any] = Field(default_factory=dict)
    retries: int = Field(default=1, ge=0)
    """A failed run is retried this many times, then reported; the others go on."""


def load_sweep(path: Path) -> SweepSpec:
    return load_strict(Path(path), SweepSpec, "sweep spec")


def parse_seeds(text: str) -> tuple[int, ...]:
    """``0-4`` or ``0,2,5`` or a mix: ``0-2,7``."""
    seeds: list[int] = []
    for part in text.split(","):
        part = part.strip()
        try:
            if "-" in part:
                lo, hi = (int(x) for x in part.split("-", 1))
                if hi < lo:
                    raise ValueError
                seeds += range(lo, hi + 1)
            elif part:
                seeds.append(int(part))
        except ValueError:
            raise ValueError(f"invalid --seeds {text!r}: use e.g. 0-4 or 0,2,5") from None
    if not seeds or any(s < 0 for s in seeds):
        raise ValueError(f"invalid --seeds {text!r}: need at least one non-negative seed")
    return tuple(dict.fromkeys(seeds))
