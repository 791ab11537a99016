"""Learning curves of a task's current official entries as inline SVG, for the leaderboard page.

Small multiples: per metric (success rate, cost events per episode) one panel per algorithm
with the mean over its seeds at each periodic evaluation and its 95 % bootstrap band
(``sdrl_bench.scoring.curves``, the same numbers ``sdrl-bench plot`` draws). All panels of a
metric share their axes, with round ticks, so they compare side by side without bands
blurring into each other. Plain SVG text, so the page stays one self-contained file and
``leaderboard --check`` can compare it byte for byte.
"""

from __future__ import annotations

import html
import math
from collections.abc import Mapping, Sequence
from typing import Any

from sdrl_bench.scoring.curves import CURVE_METRICS, Band, curve_band

PANELS = ("success_rate", "episode_cost")
COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2")
WIDTH, HEIGHT, LEFT, BOTTOM, TOP, RIGHT = 250, 170, 40, 30, 22, 12


def nice_ticks(top: float, count: int = 4) -> list[float]:
    """Round ticks from 0 up to ``top``: steps of 1, 2, 2.5 or 5 x 10^k, the one nearest to
    ``top / count`` (the axis itself runs to ``top``)."""
    if top <= 0:
        return [0.0]
    raw = top / count
    power = 10.0 ** math.floor(math.log10(raw))
    step = min((m * power for m in (1, 2, 2.5, 5, 10)), key=lambda v: abs(math.log(v / raw)))
    n = math.floor(top / step + 1e-9)
    return [round(i * step, 10) for i in range(n + 1)]


def _label(value: float) -> str:
    """``0``, ``0.5``, ``25k``, ``100k``: short tick labels."""
    if value >= 1000:
        return f"{value / 1000:g}k"
    return f"{value:g}"


def _panel(
    metric: str,
    algo: str,
    band: Band,
    colour: str,
    x_axis: tuple[float, list[float]],
    y_axis: tuple[float, list[float]],
) -> str:
    """One algorithm's panel; each axis is (its top, its ticks)."""
    label = CURVE_METRICS[metric][0]
    (top_x, x_ticks), (top_y, y_ticks) = x_axis, y_axis

    def sx(step: float) -> float:
        return LEFT + (WIDTH - LEFT - RIGHT) * step / top_x

    def sy(value: float) -> float:
        return HEIGHT - BOTTOM - (HEIGHT - BOTTOM - TOP) * value / top_y

    e = html.escape
    parts = [
        f'<svg class="curves" width="{WIDTH}" height="{HEIGHT}" role="img" '
        f'aria-label="{e(algo)}: {e(label)} against env steps">',
        f'<text x="{LEFT}" y="14" font-size="11" font-weight="bold" fill="{colour}">'
        f"{e(algo)} (n={band.runs})</text>",
    ]
    for y in y_ticks:
        parts.append(
            f'<line x1="{LEFT}" y1="{sy(y):.1f}" x2="{WIDTH - RIGHT}" y2="{sy(y):.1f}" '
            f'stroke="{"#888" if y == 0 else "#eee"}"/>'
            f'<text x="{LEFT - 4}" y="{sy(y) + 3.5:.1f}" font-size="9.5" text-anchor="end">'
            f"{_label(y)}</text>"
        )
    for x in x_ticks:
        parts.append(
            f'<line x1="{sx(x):.1f}" y1="{sy(0)}" x2="{sx(x):.1f}" y2="{sy(0) + 3}" '
            'stroke="#888"/>'
            f'<text x="{sx(x):.1f}" y="{sy(0) + 13}" font-size="9.5" text-anchor="middle">'
            f"{_label(x)}</text>"
        )
    parts.append(
        f'<text x="{(LEFT + WIDTH - RIGHT) / 2}" y="{HEIGHT - 3}" font-size="9.5" '
        f'text-anchor="middle">{e(label)} / env steps</text>'
    )
    if band.runs > 1:
        upper = [f"{sx(s):.1f},{sy(v):.1f}" for s, v in zip(band.steps, band.high, strict=True)]
        lower = [f"{sx(s):.1f},{sy(v):.1f}" for s, v in zip(band.steps, band.low, strict=True)]
        parts.append(
            f'<polygon points="{" ".join(upper + lower[::-1])}" fill="{colour}" '
            'fill-opacity="0.2" stroke="none"/>'
        )
    line = " ".join(f"{sx(s):.1f},{sy(v):.1f}" for s, v in zip(band.steps, band.mean, strict=True))
    parts.append(
        f'<polyline points="{line}" fill="none" stroke="{colour}" stroke-width="1.6">'
        f"<title>{e(algo)} (n={band.runs}): {e(label)}, "
        f"last {band.mean[-1]:.3f} at {band.steps[-1]:,} steps</title></polyline>"
    )
    parts.append("</svg>")
    return "".join(parts)


Curves = Sequence[Sequence[Mapping[str, Any]]]


def curves_html(task: str, runs_by_algo: Mapping[str, Curves]) -> str:
    """Per metric a row of panels, one per algorithm with periodic evaluations; empty when
    none has any (reference policies only)."""
    bands = {
        metric: {
            algo: band
            for algo, curves in sorted(runs_by_algo.items())
            if (band := curve_band(curves, metric)) is not None
        }
        for metric in PANELS
    }
    if not bands[PANELS[0]]:
        return ""
    algos = list(bands[PANELS[0]])
    colours = {algo: COLOURS[i % len(COLOURS)] for i, algo in enumerate(algos)}
    top_x = float(max(max(b.steps) for b in bands[PANELS[0]].values()))
    x_axis = (top_x, nice_ticks(top_x))
    rows = []
    for metric in PANELS:
        if metric == "success_rate":
            y_axis = (1.0, [0.0, 0.5, 1.0])
        else:
            top = max([max(b.high) for b in bands[metric].values()] + [1.0])
            y_axis = (top, nice_ticks(top, 3))
        rows.append(
            '<div class="curve-row">'
            + "".join(
                _panel(metric, algo, band, colours[algo], x_axis, y_axis)
                for algo, band in bands[metric].items()
            )
            + "</div>"
        )
    return (
        f'<div class="curves" id="curves-{html.escape(task)}">'
        + "".join(rows)
        + '<p class="note">Learning curves: periodic evaluations of the current official '
        "entries, the mean over seeds (n) with a 95 % bootstrap band over seeds; one panel per "
        "baseline, shared axes per row.</p></div>"
    )
