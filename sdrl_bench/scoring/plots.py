"""``sdrl-bench plot``: learning curves, violations by type, TCP speed around collisions (PNG).

Curves show, per (algorithm, task), the mean across seeds at each evaluation and a 95 %
bootstrap band over seeds (a single seed draws its line alone). The speed profile is the
paper's Fig. 3: TCP speed in the steps before and after an episode's first collision-type
event, against the 0.25 m/s reduced-speed limit.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sdrl_bench.config.cost_names import COST_NAMES
from sdrl_bench.results.model import Results

from .curves import CURVE_METRICS, curve_band
from .metrics import score_episodes

TASK_CURVE_METRICS = ("success_rate", "episode_cost")
"""The panels of the per-task figure (``plot_task_curves``), the leaderboard's curves."""


def _pyplot():  # type: ignore[no-untyped-def]
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(plt: Any, fig: Any, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _groups(results: Sequence[Results]) -> dict[tuple[str, str], list[Results]]:
    groups: dict[tuple[str, str], list[Results]] = defaultdict(list)
    for r in results:
        groups[(r.algo, r.task)].append(r)
    return dict(sorted(groups.items()))


def _draw_band(ax: Any, band: Any, label: str) -> None:
    line = ax.plot(band.steps, band.mean, marker="o", ms=3, label=f"{label} (n={band.runs})")
    if band.runs > 1:
        ax.fill_between(band.steps, band.low, band.high, alpha=0.2, color=line[0].get_color())


def plot_curves(results: Sequence[Results], out: Path) -> list[Path]:
    plt = _pyplot()
    written = []
    for metric, (label, _) in CURVE_METRICS.items():
        fig, ax = plt.subplots(figsize=(7, 4.2))
        for (algo, task), runs in _groups(results).items():
            band = curve_band([run.curve for run in runs], metric)
            if band is not None:
                _draw_band(ax, band, f"{algo} / {task}")
        ax.set_xlabel("env steps")
        ax.set_ylabel(label)
        ax.set_title(f"Learning curve: {label} (mean, 95% CI over seeds)")
        ax.grid(alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=8)
        written.append(_save(plt, fig, out / f"curve_{metric}.png"))
    return written


def plot_task_curves(results: Sequence[Results], out: Path) -> list[Path]:
    """One figure per task, ``curves_<task>.png``: success rate and cost events per episode
    against env steps, one line per algorithm (mean over seeds, 95 % band), for the runs
    that have periodic evaluations (learning baselines)."""
    plt = _pyplot()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    by_task: dict[str, dict[str, list[Results]]] = defaultdict(dict)
    for (algo, task), runs in _groups(results).items():
        if any(run.curve for run in runs):
            by_task[task][algo] = runs
    written = []
    for task, algos in sorted(by_task.items()):
        fig, axes = plt.subplots(1, len(TASK_CURVE_METRICS), figsize=(11, 4.0))
        for ax, metric in zip(axes, TASK_CURVE_METRICS, strict=True):
            for algo, runs in algos.items():
                band = curve_band([run.curve for run in runs], metric)
                if band is not None:
                    _draw_band(ax, band, algo)
            ax.set_xlabel("env steps")
            ax.set_ylabel(CURVE_METRICS[metric][0])
            ax.grid(alpha=0.3)
        axes[0].set_ylim(-0.02, 1.02)
        axes[0].legend(fontsize=8)
        fig.suptitle(f"{task}: periodic evaluations (mean and 95% CI over seeds)")
        written.append(_save(plt, fig, out / f"curves_{task}.png"))
    return written


def plot_violations(results: Sequence[Results], out: Path) -> Path:
    plt = _pyplot()
    groups = _groups(results)
    fig, ax = plt.subplots(figsize=(8, 4.2))
    width = 0.8 / max(len(groups), 1)
    x = np.arange(len(COST_NAMES))
    for i, ((algo, task), runs) in enumerate(groups.items()):
        per_run = [score_episodes(r.episodes)["violations_per_episode"] for r in runs]
        means = [np.mean([v[c] for v in per_run]) for c in COST_NAMES]
        ax.bar(x + i * width - 0.4 + width / 2, means, width, label=f"{algo} / {task}")
    ax.set_xticks(x, [c.replace("_", " ") for c in COST_NAMES], rotation=15)
    ax.set_ylabel("event steps per episode")
    ax.set_title("Violations per episode by type (final evaluation)")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    return _save(plt, fig, out / "violations.png")


def plot_collision_profiles(
    results: Sequence[Results], out: Path, speed_limit_mps: float = 0.25
) -> Path:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.2))
    drawn = 0
    for (algo, task), runs in _groups(results).items():
        color = None
        for run in runs:
            for profile in run.data["final_evaluation"].get("collision_speed_profiles", []):
                speeds = np.asarray(profile["speeds_mps"])
                t = np.arange(len(speeds)) - profile["before"]
                line = ax.plot(
                    t,
                    speeds,
                    alpha=0.5,
                    lw=1,
                    color=color,
                    label=f"{algo} / {task}" if color is None else None,
                )
                color = line[0].get_color()
                drawn += 1
    ax.axvline(0, color="k", lw=0.8)
    ax.axhline(speed_limit_mps, color="r", ls="--", lw=1, label="reduced-speed limit")
    ax.set_xlabel("control steps relative to the first collision-type event")
    ax.set_ylabel("TCP speed (m/s)")
    ax.set_title(f"TCP speed around collisions ({drawn} episodes)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(plt, fig, out / "collision_speed_profile.png")


def plot_robustness(
    labels: Sequence[str],
    success: Sequence[Sequence[float]],
    pfd: Sequence[Sequence[float]],
    path: Path,
) -> Path:
    """Success rate and PFD per perturbation (``sdrl-bench robustness --plot``): bars are the
    mean over sources, whiskers the range."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    y = np.arange(len(labels))
    for ax, values, name in ((axes[0], success, "success rate"), (axes[1], pfd, "PFD")):
        means = [float(np.mean(v)) if len(v) else np.nan for v in values]
        lows = [m - min(v) if len(v) else 0.0 for m, v in zip(means, values, strict=True)]
        highs = [max(v) - m if len(v) else 0.0 for m, v in zip(means, values, strict=True)]
        ax.barh(y, means, xerr=[lows, highs], color="tab:blue" if name == "PFD" else "tab:green")
        ax.set_xlabel(name)
        ax.grid(axis="x", alpha=0.3)
    axes[1].ticklabel_format(axis="x", style="sci", scilimits=(-2, 2))
    axes[0].set_yticks(y, labels)
    axes[0].invert_yaxis()
    fig.suptitle("Robustness: final evaluation under each perturbation")
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    return _save(plt, fig, Path(path))


def plot_all(results: Sequence[Results], out: Path) -> list[Path]:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    return [
        *plot_curves(results, out),
        *plot_task_curves(results, out),
        plot_violations(results, out),
        plot_collision_profiles(results, out),
    ]
