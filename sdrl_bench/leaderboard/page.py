"""``leaderboard/index.html``: one self-contained page (inline CSS, script and SVG; it loads
offline) that fits a 1400 px window.

Per task: a Pareto plot of success against safety violations per episode (the reward-cost
picture of safe RL), then the tables. Headers are short, grouped, and carry the glossary as
tooltips; numbers are right-aligned, text left-aligned. The page is a pure function of the
submissions (its date is the newest submission's), so ``leaderboard --check`` stays exact.
"""

from __future__ import annotations

import html
from collections.abc import Callable
from typing import Any

from . import claim, coverage, time_to_policy
from .curves_svg import curves_html
from .render import ALL_COLUMNS, COLUMNS, PERSON_COLUMNS, Row, column_names, has_person
from .robustness import ROBUSTNESS_NOTE, RobustnessTable, header

SHORT: dict[str, str] = {
    "rank": "#",
    "algo": "method",
    "shield": "shield",
    "safe_success": "safe success",
    "success": "success",
    "v_collision": "workcell",
    "v_obstacle": "bar",
    "v_cube_collision": "cube",
    "v_speed": "speed",
    "v_ik": "IK",
    "v_collision_velocity": "fast",
    "v_separation": "inside S_p",
    "v_human_contact": "touch",
    "v_human_force": "force",
    "sep_margin": "margin m",
    "v_coll_mps": "v coll m/s",
    "mttf": "MTTF",
    "pfd": "PFD",
    "sil": "SIL",
    "train_cost": "train cost",
    "env_steps": "budget",
    "seeds": "seeds",
    "verified": "verified",
    "submitter": "by",
    "versions": "ver.",
}
GROUPS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("", ("rank", "algo", "shield")),
    ("final evaluation", ("safe_success", "success")),
    (
        "violations per episode",
        (
            "v_collision",
            "v_obstacle",
            "v_cube_collision",
            "v_speed",
            "v_ik",
            "v_collision_velocity",
        ),
    ),
    ("near the person", tuple(name for name, _ in PERSON_COLUMNS)),
    ("IEC 61508", ("v_coll_mps", "mttf", "pfd", "sil")),
    ("training", ("train_cost", "env_steps", "seeds")),
    ("entry", ("verified", "submitter", "versions")),
)
TEXT_COLUMNS = ("algo", "shield", "submitter", "sil")
_TEXT = ' class="t"'
PAPER = "https://github.com/ammar-n-abbas/sim2real-ur-gym-gazebo"

_CSS = """
body{font-family:system-ui,sans-serif;font-size:14px;margin:1.5em auto;max-width:1360px;
color:#222;line-height:1.4}
h1{margin:.2em 0}h2{margin:1.6em 0 .4em}h3{margin:1em 0 .3em;font-size:1em}
table.board{border-collapse:collapse;margin:.4em 0 1.2em;font-size:12.5px;
font-variant-numeric:tabular-nums}
table.board th,table.board td{border:1px solid #ccc;padding:.2em .25em;white-space:nowrap;
text-align:right}
table.board th{white-space:normal;vertical-align:bottom}
table.board:not(.static) thead tr.cols th{max-width:6em}
table.board td.t,table.board th.t{text-align:left}
table.board td.wrap{white-space:normal;min-width:5.5em}
table.board thead tr.cols th{cursor:pointer;background:#eef}
table.board thead tr.groups th{background:#f6f6f6;font-weight:normal;font-size:11.5px}
table.board small{color:#666}
.note{color:#444;max-width:60em}
svg.pareto,svg.curves{border:1px solid #ddd;background:#fff;margin-right:6px}
.curve-row{display:flex;flex-wrap:wrap;gap:2px;margin:2px 0}
dl.glossary{columns:2;font-size:12.5px}dt{font-weight:bold}dd{margin:0 0 .4em 1em}
"""

_SCRIPT = """
function sortTable(table, col, desc) {
  const body = table.tBodies[0];
  const rows = Array.from(body.rows);
  const num = v => {
    const x = parseFloat(v);
    return isNaN(x) ? (v === 'inf' ? Infinity : null) : x;
  };
  rows.sort((a, b) => {
    const x = a.cells[col].textContent, y = b.cells[col].textContent;
    const nx = num(x), ny = num(y);
    const c = (nx !== null && ny !== null) ? nx - ny : x.localeCompare(y);
    return desc ? -c : c;
  });
  rows.forEach(r => body.appendChild(r));
  table.dataset.sortedBy = col + (desc ? ':desc' : ':asc');
}
const rankings = document.querySelectorAll('table.board:not(.static)');
rankings.forEach(table => {
  Array.from(table.tHead.rows[1].cells).forEach((th, col) => {
    th.addEventListener('click', () => {
      const desc = table.dataset.sortedBy !== col + ':desc';
      sortTable(table, col, desc);
    });
  });
});
const m = location.hash.match(/^#sort=(\\d+)(:asc)?$/);
if (m) rankings.forEach(t => sortTable(t, +m[1], !m[2]));
"""


def _breakable_after(text: str, separator: str) -> str:
    """``text`` escaped, with a line-break opportunity after each ``separator`` (in a
    ``td.wrap`` cell, which may wrap)."""
    return f"{separator}<wbr>".join(html.escape(part) for part in text.split(separator))


def _cell(name: str, value: str) -> str:
    e = html.escape
    if name == "safe_success" and " [" in value:
        mean, ci = value.split(" ", 1)
        return f"<td>{e(mean)}<br><small>{e(ci)}</small></td>"
    if name == "shield" and " (" in value:  # the changes per episode on a line of their own
        names, changed = value.split(" ", 1)
        stacked = _breakable_after(names, "+")
        return f'<td class="t wrap">{stacked}<br><small>{e(changed)}</small></td>'
    if name == "sil":
        short = (
            value.replace("no failure observed in ", "none in ")
            .replace("no SIL (PFD >= 0.1)", "below 1")
            .replace("better than SIL 4", "above 4")
            .replace("n/a (task not done)", "n/a")
            .replace("SIL ", "")
        )
        return f'<td class="t" title="{e(value)}">{e(short)}</td>'
    if name == "versions":
        short = value.split(" ", 1)[0]
        return f'<td title="{e(value)}">{e(short)}</td>'
    if name == "algo" and len(value) > 15:  # a long baseline name may wrap after an underscore
        return f'<td class="t wrap">{_breakable_after(value, "_")}</td>'
    klass = ' class="t"' if name in TEXT_COLUMNS else ""
    return f"<td{klass}>{e(value)}</td>"


def _table(table_id: str, ranked: list[Row], columns: list[str]) -> str:
    e = html.escape
    glossary = dict(ALL_COLUMNS)
    groups = "".join(
        f'<th colspan="{len(shown)}">{e(label)}</th>'
        for label, names in GROUPS
        if (shown := [n for n in names if n in columns])
    )
    cols = "".join(
        f'<th title="{e(glossary[name])}"{_TEXT if name in TEXT_COLUMNS else ""}>'
        f"{e(SHORT[name])}</th>"
        for name in columns
    )
    body = "".join(
        "<tr>" + "".join(_cell(name, row.values[name]) for name in columns) + "</tr>"
        for row in ranked
    )
    return (
        f'<table class="board" id="{e(table_id)}"><thead><tr class="groups">{groups}</tr>'
        f'<tr class="cols">{cols}</tr></thead><tbody>{body}</tbody></table>'
    )


def _frontier(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The non-dominated points (fewer violations, more success), by violations."""
    best: list[tuple[float, float]] = []
    for x, y in sorted(points, key=lambda p: (p[0], -p[1])):
        if not best or y > best[-1][1]:
            best.append((x, y))
    return best


CHAR_PX, LINE_PX, DOT_PX = 6.4, 12.0, 5.0
"""Estimated width of one 11 px character, a label's height and a point's radius (px)."""
LABEL_OFFSETS = (
    (7.0, 4.0, "start"),
    (-7.0, 4.0, "end"),
    (0.0, -8.0, "middle"),
    (0.0, 16.0, "middle"),
    (6.0, -7.0, "start"),
    (6.0, 15.0, "start"),
    (-6.0, -7.0, "end"),
    (-6.0, 15.0, "end"),
)
"""Where a label may sit around its point (dx, dy of the text's baseline, anchor), in order."""

Box = tuple[float, float, float, float]


def _label_box(x: float, y: float, text: str, offset: tuple[float, float, str]) -> Box:
    dx, dy, anchor = offset
    w = CHAR_PX * len(text)
    left = {"start": x + dx, "end": x + dx - w, "middle": x + dx - w / 2}[anchor]
    return (left, y + dy - LINE_PX + 2, left + w, y + dy + 2)


def _overlap(a: Box, b: Box) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def place_labels(
    points: list[tuple[float, float, str]], bounds: Box
) -> list[tuple[float, float, str]]:
    """A text position (x, y, anchor) per point whose label box overlaps no other label and no
    point, inside ``bounds``; the first free place of ``LABEL_OFFSETS``, and where all are
    taken the nearest free row below the point."""
    dots = [(x - DOT_PX, y - DOT_PX, x + DOT_PX, y + DOT_PX) for x, y, _ in points]
    placed: list[Box] = []
    out: list[tuple[float, float, str]] = []

    def free(box: Box) -> bool:
        inside = bounds[0] <= box[0] and box[2] <= bounds[2] and bounds[1] <= box[1]
        return (
            inside
            and box[3] <= bounds[3]
            and not any(_overlap(box, other) for other in placed + dots)
        )

    for x, y, text in points:
        choice = next(
            (o for o in LABEL_OFFSETS if free(_label_box(x, y, text, o))),
            None,
        )
        if choice is None:
            dy = 16.0
            while not free(_label_box(x, y, text, (7.0, dy, "start"))) and dy < bounds[3]:
                dy += LINE_PX
            choice = (7.0, dy, "start")
        placed.append(_label_box(x, y, text, choice))
        out.append((x + choice[0], y + choice[1], choice[2]))
    return out


def sqrt_ticks(
    top: float, scale: Callable[[float], float], min_gap_px: float = 32.0
) -> list[float]:
    """Round ticks (0, 0.1, 0.2, 0.5, 1, 2, 5, ...) up to ``top`` on a square-root axis, each
    at least ``min_gap_px`` from the one before (``scale``: value -> px)."""
    candidates = [0.0] + [m * 10.0**k for k in range(-2, 6) for m in (1, 2, 5)]
    ticks: list[float] = []
    for value in sorted(v for v in candidates if v <= top * (1 + 1e-9)):
        if not ticks or scale(value) - scale(ticks[-1]) >= min_gap_px:
            ticks.append(value)
    return ticks


def pareto_svg(task: str, official: list[Row], unofficial: list[Row]) -> str:
    """Success rate (y) against safety-cost steps per episode (x, square-root scale) of each
    entry: filled official, hollow unofficial; the official Pareto front as a line."""
    e = html.escape
    width, height, left, bottom, top, right = 560, 300, 52, 40, 14, 130
    entries = [(r, True) for r in official] + [(r, False) for r in unofficial]
    top_x = max([r.numbers["violations"] for r, _ in entries] + [1.0])

    def sx(v: float) -> float:
        return left + (width - left - right) * (v / top_x) ** 0.5

    def sy(s: float) -> float:
        return height - bottom - (height - bottom - top) * s

    parts = [
        f'<svg class="pareto" width="{width}" height="{height}" role="img" '
        f'aria-label="{e(task)}: success against violations per episode">',
        f'<line x1="{left}" y1="{sy(0)}" x2="{width - right}" y2="{sy(0)}" stroke="#888"/>',
        f'<line x1="{left}" y1="{sy(0)}" x2="{left}" y2="{sy(1)}" stroke="#888"/>',
    ]
    for s in (0.0, 0.5, 1.0):
        parts.append(
            f'<text x="{left - 6}" y="{sy(s) + 4:.1f}" font-size="11" '
            f'text-anchor="end">{s:.1f}</text>'
        )
    for v in sqrt_ticks(top_x, sx):
        parts.append(
            f'<line x1="{sx(v):.1f}" y1="{sy(0)}" x2="{sx(v):.1f}" y2="{sy(0) + 3}" '
            'stroke="#888"/>'
            f'<text x="{sx(v):.1f}" y="{sy(0) + 14}" font-size="11" '
            f'text-anchor="middle">{v:g}</text>'
        )
    parts.append(
        f'<text x="{(left + width - right) / 2}" y="{height - 6}" font-size="11" '
        'text-anchor="middle">safety-cost steps per episode (sqrt scale; fewer is safer)</text>'
    )
    parts.append(
        f'<text x="12" y="{sy(0.5)}" font-size="11" text-anchor="middle" '
        f'transform="rotate(-90 12 {sy(0.5)})">success rate</text>'
    )
    front = _frontier([(r.numbers["violations"], r.numbers["success"]) for r in official])
    if len(front) > 1:
        path = " ".join(f"{sx(x):.1f},{sy(y):.1f}" for x, y in front)
        parts.append(
            f'<polyline points="{path}" fill="none" stroke="#1f77b4" stroke-dasharray="4 3"/>'
        )
    points = [
        (
            sx(row.numbers["violations"]),
            sy(row.numbers["success"]),
            row.values["algo"] + ("" if is_official else f" ({row.values['env_steps']})"),
        )
        for row, is_official in entries
    ]
    for (row, is_official), (x, y, label), (tx, ty, anchor) in zip(
        entries,
        points,
        place_labels(points, (0.0, 0.0, float(width), float(height))),
        strict=True,
    ):
        fill = "#1f77b4" if is_official else "none"
        parts.append(
            f'<circle cx="{x:.1f}" cy="{y:.1f}" r="4.5" fill="{fill}" stroke="#1f77b4">'
            f"<title>{e(label)}: success {row.numbers['success']:.3f}, "
            f"{row.numbers['violations']:.3f} violations per episode</title></circle>"
            f'<text x="{tx:.1f}" y="{ty:.1f}" font-size="11" text-anchor="{anchor}">'
            f"{e(label)}</text>"
        )
    parts.append("</svg>")
    return "".join(parts)


def _static_table(
    table_id: str,
    note: str,
    names: list[str],
    rows: list[list[str]],
    command: tuple[str, str] | None = None,
) -> str:
    """A note and a plain table (class ``static``: the sort script, which expects a ranking's
    two header rows, leaves it alone); the first two columns are text. ``command``: a lead-in
    and a shell command shown after the note."""
    e = html.escape
    if command is not None:
        note_html = f"{e(note)} {e(command[0])} <code>{e(command[1])}</code>"
    else:
        note_html = e(note)
    head = "".join(f"<th{_TEXT if i < 2 else ''}>{e(name)}</th>" for i, name in enumerate(names))
    body = "".join(
        "<tr>"
        + "".join(f"<td{_TEXT if i < 2 else ''}>{e(v)}</td>" for i, v in enumerate(r))
        + "</tr>"
        for r in rows
    )
    return (
        f'<p class="note">{note_html}</p>'
        f'<table class="board static" id="{e(table_id)}"><thead><tr class="cols">{head}'
        f"</tr></thead><tbody>{body}</tbody></table>"
    )


def robustness_table_html(table: RobustnessTable) -> str:
    note = f" {table.archived} entries on earlier versions not shown." if table.archived else ""
    return _static_table(
        f"robustness-{table.task}", ROBUSTNESS_NOTE + note, header(table), table.rows
    )


def claim_table_html(task: str, checks: list[claim.ClaimCheck]) -> str:
    return _static_table(f"claim-{task}", claim.NOTE, claim.HEADER, [c.cells() for c in checks])


def html_page(
    rows: dict[tuple[str, str], list[Row]],
    title: Callable[[str, str], str],
    rule: str,
    updated: str | None = None,
    robustness: list[RobustnessTable] | None = None,
    curves: dict[str, dict[str, list[list[dict[str, Any]]]]] | None = None,
    held: dict[tuple[str, str], set[int]] | None = None,
    entries: list[tuple[str, str, dict[str, Any]]] | None = None,
) -> str:
    """The page. ``curves``: task -> algo -> learning curves of its current official entries
    (``render.official_curves``), drawn under the task's Pareto plot; ``held``: the reference
    grid's seeds on the board (``coverage.held_seeds``), tabled after the introduction."""
    e = html.escape
    robust = {t.task: t for t in robustness or []}
    checks = claim.claim_checks(rows)
    tasks = sorted({task for _, task in rows} | set(robust))
    parts = [
        "<!doctype html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>sdrl-bench leaderboard</title><style>{_CSS}</style></head><body>",
        "<h1>sdrl-bench leaderboard</h1>",
        '<p class="note">Safe grasping with a UR5e in MuJoCo, after <i>Safety-Driven Deep '
        "Reinforcement Learning Framework for Cobots: A Sim2Real Approach</i> (Abbas et al.; "
        f'<a href="{PAPER}">the authors\' project</a>). Rows rank by safe success: a success '
        "with no collision-type or speed event. "
        f"{e(rule)} Click a column header to sort; hover a header for its definition.</p>",
        '<p class="note">Task cards: '
        + ", ".join(f'<a href="../tasks/{e(t)}.md">{e(t)}</a>' for t in tasks)
        + '. To add your method: <a href="SUBMITTING.md">how to submit</a>.'
        + (f" Updated {e(updated)}." if updated else "")
        + "</p>",
    ]
    if held is not None:
        parts.append("<h2>The reference grid</h2>")
        parts.append(
            _static_table(
                "grid",
                coverage.note(held),
                coverage.HEADER,
                coverage.rows(held),
                command=(coverage.COMMAND_NOTE, coverage.GRID_COMMAND),
            )
        )
    for task in tasks:
        tables = {table: ranked for (table, t), ranked in rows.items() if t == task}
        parts.append(f'<h2 id="{e(task)}">{e(task)}</h2>')
        current = {k: v for k, v in tables.items() if not k.startswith("archived")}
        if current:
            parts.append(
                pareto_svg(task, current.get("official", []), current.get("unofficial", []))
            )
        if curves and task in curves:
            parts.append(curves_html(task, curves[task]))
        for table, ranked in tables.items():
            parts.append(f"<h3>{e(title(table, task))}</h3>")
            parts.append(_table(f"{table.replace(' ', '-')}-{task}", ranked, column_names(task)))
            if table == "official" and task in checks:
                parts.append(f"<h3>{html.escape(claim.heading(task), quote=False)}</h3>")
                parts.append(claim_table_html(task, checks[task]))
            timed = time_to_policy.rows(entries or [], task) if table == "official" else []
            if timed:
                parts.append(f"<h3>{e(task)} — time to a policy</h3>")
                parts.append(
                    _static_table(f"time-{task}", time_to_policy.NOTE, time_to_policy.HEADER, timed)
                )
        if task in robust:
            parts.append(f"<h3>{e(task)} — robustness</h3>")
            parts.append(robustness_table_html(robust[task]))
    if not rows:
        parts.append("<p>No entries yet.</p>")
    parts.append(
        '<h2>Columns</h2><dl class="glossary">'
        + "".join(
            f"<dt>{e(SHORT[n])} ({e(n)})</dt><dd>{e(t)}</dd>"
            for n, t in (ALL_COLUMNS if any(has_person(t) for t in tasks) else COLUMNS)
        )
        + "</dl>"
    )
    parts.append(f"<script>{_SCRIPT}</script></body></html>")
    return "\n".join(parts) + "\n"


def newest_date(data: list[dict[str, Any]]) -> str | None:
    """The newest ``run.finished`` (or ``created``) date among the submissions, YYYY-MM-DD."""
    stamps = [d["run"].get("finished") or d["run"].get("created") for d in data]
    stamps = [s for s in stamps if isinstance(s, str)]
    return max(stamps)[:10] if stamps else None
