"""Provenance recorded in every results file: versions, git commit, hardware."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from importlib import metadata
from typing import Any

from sdrl_bench.config.cpu import this_cpu
from sdrl_bench.config.paths import repo_root

PACKAGES = (
    "sdrl-bench",
    "mujoco",
    "robosuite",
    "gymnasium",
    "stable-baselines3",
    "sb3-contrib",
    "torch",
    "numpy",
)


def package_versions() -> dict[str, str | None]:
    versions: dict[str, str | None] = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def git_state() -> dict[str, Any]:
    root = repo_root()
    if root is None:
        return {"commit": None, "dirty": None}

    def git(*args: str) -> str:
        return subprocess.run(
            ["git", "-C", str(root), *args], capture_output=True, text=True, check=True, timeout=10
        ).stdout.strip()

    try:
        commit = git("rev-parse", "HEAD")
        dirty = bool(git("status", "--porcelain", "--untracked-files=no"))
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}
    return {"commit": commit, "dirty": dirty}


def hardware() -> dict[str, Any]:
    """The machine; ``cpu`` is its kind (``config.cpu``), the unit of bit-for-bit retraining."""
    cpu = this_cpu()
    return {
        "platform": platform.platform(),
        "machine": platform.machine(),
        "processor": platform.processor() or None,
        "cpu_vendor": cpu.vendor,
        "cpu_model": cpu.model_name,
        "cpu": cpu.record(),
        "cpu_count": os.cpu_count(),
        "python": sys.version.split()[0],
    }


def provenance(git: dict[str, Any] | None = None) -> dict[str, Any]:
    """Package versions, git state and hardware of this process; ``git``: a state already read
    (a run's starting commit), so that git is not asked again."""
    return {
        "packages": package_versions(),
        "git": git_state() if git is None else git,
        "hardware": hardware(),
    }
