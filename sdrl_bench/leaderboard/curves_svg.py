"""Learning curves of a task's current official entries as inline SVG, for the leaderboard page.

Two panels per task, success rate and cost events per episode against env steps, one line per
algorithm (mean over its seeds at each periodic evaluation) with its 95 % bootstrap band
(``sdrl_bench.scoring.curves``, the same numbers ``sdrl-bench plot`` draws). Plain SVG text, so
the page stays one self-contained file and ``leaderboard --check`` can compare it byte for byte.
"""

from __future__ import annotations

import html
from collections.abc import Mapping, Sequence
from typing import Any

from sdrl_bench.scoring.curves import CURVE_METRICS, Band, curve_band

PANELS = ("success_rate", "episode_cost")
COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2")
WIDTH, HEIGHT, LEFT, BOTTOM, TOP, RIGHT = 330, 230, 46, 36, 12, 10


def _panel(metric: str, bands: Mapping[str, Band], colours: Mapping[str, str]) -> str:
    label = CURVE_METRICS[metric][0]
    top_x = max(max(b.steps) for b in bands.values())
    top_y = 1.0 if metric == "success_rate" else max([max(b.high) for b in bands.values()] + [1e-9])

    def sx(step: float) -> float:
        return LEFT + (WIDTH - LEFT - RIGHT) * step / top_x

    def sy(value: float) -> float:
        return HEIGHT - BOTTOM - (HEIGHT - BOTTOM - TOP) * value / top_y

    parts = [
        f'<svg class="curves" width="{WIDTH}" height="{HEIGHT}" role="img" '
        f'aria-label="{html.escape(label)} against env steps">',
        f'<line x1="{LEFT}" y1="{sy(0)}" x2="{WIDTH - RIGHT}" y2="{sy(0)}" stroke="#888"/>',
        f'<line x1="{LEFT}" y1="{sy(0)}" x2="{LEFT}" y2="{TOP}" stroke="#888"/>',
        f'<text x="{LEFT - 5}" y="{sy(top_y) + 4:.1f}" font-size="10" text-anchor="end">'
        f"{top_y:.3g}</text>",
        f'<text x="{LEFT - 5}" y="{sy(0) + 4:.1f}" font-size="10" text-anchor="end">0</text>',
        f'<text x="{sx(top_x):.1f}" y="{sy(0) + 13}" font-size="10" text-anchor="end">'
        f"{top_x:,}</text>",
        f'<text x="{(LEFT + WIDTH - RIGHT) / 2}" y="{HEIGHT - 18}" font-size="10" '
        'text-anchor="middle">env steps</text>',
        f'<text x="{(LEFT + WIDTH - RIGHT) / 2}" y="{HEIGHT - 4}" font-size="11" '
        f'text-anchor="middle">{html.escape(label)}</text>',
    ]
    for algo, band in bands.items():
        colour = colours[algo]
        if band.runs > 1:
            upper = [f"{sx(s):.1f},{sy(v):.1f}" for s, v in zip(band.steps, band.high, strict=True)]
            lower = [f"{sx(s):.1f},{sy(v):.1f}" for s, v in zip(band.steps, band.low, strict=True)]
            parts.append(
                f'<polygon points="{" ".join(upper + lower[::-1])}" fill="{colour}" '
                'fill-opacity="0.18" stroke="none"/>'
            )
        points = zip(band.steps, band.mean, strict=True)
        line = " ".join(f"{sx(s):.1f},{sy(v):.1f}" for s, v in points)
        parts.append(
            f'<polyline points="{line}" fill="none" stroke="{colour}" stroke-width="1.6">'
            f"<title>{html.escape(algo)} (n={band.runs}): {html.escape(label)}, "
            f"last {band.mean[-1]:.3f} at {band.steps[-1]:,} steps</title></polyline>"
        )
    parts.append("</svg>")
    return "".join(parts)


Curves = Sequence[Sequence[Mapping[str, Any]]]


def curves_html(task: str, runs_by_algo: Mapping[str, Curves]) -> str:
    """The two panels and a legend for ``task``; empty when no entry has periodic evaluations
    (reference policies only)."""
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
    legend = " ".join(
        f'<span style="color:{colours[a]}">&#9632;</span> {html.escape(a)} '
        f"(n={bands[PANELS[0]][a].runs})"
        for a in algos
    )
    return (
        f'<div class="curves" id="curves-{html.escape(task)}">'
        + "".join(_panel(metric, bands[metric], colours) for metric in PANELS)
        + f'<p class="note">Learning curves (periodic evaluations; mean over seeds, 95 % '
        f"bootstrap band over seeds): {legend}</p></div>"
    )
