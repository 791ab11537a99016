"""The standard tables: violations (paper Table II), success (Table III), SIL figures (Table IV).

Runs are grouped (by algorithm and task by default); each run is scored on its final-evaluation
records, and a cell is the mean over the group's runs, with a 95 % bootstrap CI over runs when
there are several. Columns are grouped by task (normal vs obstacle scenario side by side), one
column per algorithm. Formats: rich ``table``, ``markdown``, ``csv``, ``latex``, ``json``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sdrl_bench.config.cost_names import COST_NAMES, LATER_COSTS
from sdrl_bench.results.model import Results, load_results
from sdrl_bench.scoring.formats import markdown_table, rich_text

from .aggregate import stratified_bootstrap_ci
from .metrics import score_episodes

FORMATS = ("table", "markdown", "csv", "latex", "json")
GROUP_KEYS = ("algo", "task")

VIOLATION_ROWS = (
    ("Collision", ("violations_per_episode", "collision")),
    ("Obstacle collision", ("violations_per_episode", "obstacle")),
    ("Cube (object) collision", ("violations_per_episode", "cube_collision")),
    ("Speed violation", ("violations_per_episode", "speed")),
    ("IK violation", ("violations_per_episode", "ik")),
    ("Velocity violation", ("violations_per_episode", "collision_velocity")),
    ("Velocity during collision (m/s)", ("velocity_during_collision_mps",)),
)
SUCCESS_ROWS = (
    ("Success rate", ("success_rate",)),
    ("Success count", ("success_count",)),
    ("Safety-driven success rate", ("safe_success_rate",)),
    ("Safety-driven success count", ("safe_success_count",)),
    ("Average return", ("average_return",)),
    ("Normalized return", ("normalized_return",)),
)
SIL_ROWS = (
    ("MTTF (steps)", ("mttf_steps",)),
    ("PFD", ("pfd",)),
    ("RRF", ("rrf",)),
    ("SIL", ("sil",)),
)
PERSON_ROWS = (
    ("Separation (moving inside S_p)", ("violations_per_episode", "separation")),
    ("Human contact", ("violations_per_episode", "human_contact")),
    ("Human force above limit", ("violations_per_episode", "human_force")),
    ("Min separation margin (m), mean", ("min_separation_margin_m",)),
    ("Min separation margin (m), worst", ("worst_separation_margin_m",)),
)
SHIELD_ROWS = (
    ("Interventions (steps changed)", ("shield_interventions_per_episode",)),
    ("Mean change |a_policy - a_executed|", ("shield_change",)),
)
COST_ROWS = (*VIOLATION_ROWS[:-1], *PERSON_ROWS[:3])
"""One row per cost of the vector, in its order (``config.cost_names.COST_NAMES``)."""
assert tuple(path[1] for _, path in COST_ROWS) == COST_NAMES
TRAINING_ROWS = (
    *((label, ("training_cost_rate", path[1])) for label, path in COST_ROWS),
    ("All costs", ("training_cost_rate", "total")),
)
CONSTRAINT_ROWS = (
    *(
        row
        for label, path in COST_ROWS
        for row in (
            (f"{label}: limit", ("constraint", f"{path[1]}_limit")),
            (f"{label}: constrained in training", ("constraint", f"{path[1]}_constrained")),
            (f"{label}: measured", path),
            (f"{label}: limit met (share of runs)", ("constraint", f"{path[1]}_met")),
        )
    ),
    ("All limits met (share of runs)", ("constraint", "all_met")),
    ("All constrained costs' limits met (share of runs)", ("constraint", "constrained_met")),
)
TABLES = {
    "violations": ("Violations per episode (paper Table II)", VIOLATION_ROWS),
    "success": ("Success (paper Table III)", SUCCESS_ROWS),
    "sil": ("Functional safety, IEC 61508 low demand (paper Table IV)", SIL_ROWS),
    "person": (
        "Near the person, ISO/TS 15066 (events per episode; margin = separation - S_p)",
        PERSON_ROWS,
    ),
    "shield": ("Safety shield, per episode (what the filter changed)", SHIELD_ROWS),
    "training": ("Cost during training (events per training env step)", TRAINING_ROWS),
    "constraints": (
        "Cost limits (event steps per episode) of constrained baselines, final evaluation",
        CONSTRAINT_ROWS,
    ),
}
DEFAULT_TABLES = ("violations", "success", "sil")
"""``person`` is added to these when any run is on a task with a person, ``shield`` when any
run is of a shielded baseline, ``training`` when any
run recorded its training cost, ``constraints`` when any run is of a constrained (Lagrangian,
PID) baseline."""


@dataclass(frozen=True)
class Cell:
    value: Any
    """Mean over runs (a string for the SIL band: the band of the mean PFD)."""
    low: float | None = None
    high: float | None = None
    runs: int = 1


@dataclass(frozen=True)
class Group:
    key: tuple[str, ...]
    runs: list[Results]
    scores: list[dict[str, Any]]


def group_results(results: Sequence[Results], by: Sequence[str] = GROUP_KEYS) -> list[Group]:
    unknown = sorted(set(by) - set(GROUP_KEYS))
    if unknown:
        raise ValueError(f"unknown --by keys {unknown}; valid: {', '.join(GROUP_KEYS)}")
    if "task" not in by and len({r.task for r in results}) > 1:
        tasks = sorted({r.task for r in results})
        raise ValueError(f"results from different tasks {tasks} in one table: add --by task")
    groups: dict[tuple[str, ...], list[Results]] = {}
    for r in results:
        key = tuple(getattr(r, k) for k in by)
        groups.setdefault(key, []).append(r)
    for runs in groups.values():
        _refuse_repeated_seeds(runs)
    return [Group(key, runs, [_score(r) for r in runs]) for key, runs in sorted(groups.items())]


def _refuse_repeated_seeds(runs: Sequence[Results]) -> None:
    """Two results of one run (algo, task version, seed, budget) in one group would count a
    seed twice and narrow every interval: an error naming both files."""
    seen: dict[tuple[Any, ...], Results] = {}
    for r in runs:
        if r.seed is None:
            continue
        identity = (r.algo, r.data["final_evaluation"].get("task_id"), r.seed, r.env_steps)
        if identity in seen:
            raise ValueError(
                f"{seen[identity].path} and {r.path} are both {r.algo} seed {r.seed} on "
                f"{identity[1]} ({r.env_steps} env steps): a seed counts once; leave one out"
            )
        seen[identity] = r


def _score(run: Results) -> dict[str, Any]:
    """The scorer's figures on the final records, plus the training cost rate if recorded."""
    score = score_episodes(run.episodes)
    rate = run.training_cost_rate
    score["training_cost_rate"] = None if rate is None else {**rate, "total": sum(rate.values())}
    score["constraint"] = _constraint(run, score)
    return score


def _constraint(run: Results, score: dict[str, Any]) -> dict[str, float] | None:
    """Per cost: the protocol's limit, whether the baseline constrained it in training (1.0;
    0.0 for its ``multiplier.unconstrained_costs``) and whether the final evaluation's mean
    event steps per episode is within it (1.0) or not (0.0); None for an unconstrained
    baseline."""
    limits = _cost_limits(run)
    if limits is None:
        return None
    multiplier = ((run.data.get("provenance") or {}).get("baseline") or {}).get("multiplier")
    free = set((multiplier or {}).get("unconstrained_costs") or ())
    measured = score["violations_per_episode"]
    out: dict[str, float] = {}
    for name, limit in limits.items():
        out[f"{name}_limit"] = float(limit)
        out[f"{name}_constrained"] = float(name not in free)
        out[f"{name}_met"] = float(measured[name] <= limit)
    out["all_met"] = float(all(out[f"{n}_met"] for n in limits))
    out["constrained_met"] = float(all(out[f"{n}_met"] for n in limits if n not in free))
    return out


def _cost_limits(run: Results) -> dict[str, float] | None:
    """The protocol's cost limits when the run's baseline is constrained, else None."""
    provenance = run.data.get("provenance") or {}
    if (provenance.get("baseline") or {}).get("constraint", "none") == "none":
        return None
    return (provenance.get("protocol") or {}).get("cost_limits") or None


def _has_person(run: Results) -> bool:
    spec = (run.data.get("provenance") or {}).get("task_spec") or {}
    episodes = (run.data.get("final_evaluation") or {}).get("episodes") or []
    return (spec.get("scene") or {}).get("human") is not None or any(
        "min_separation_margin_m" in e for e in episodes
    )


def _is_shielded(run: Results) -> bool:
    episodes = (run.data.get("final_evaluation") or {}).get("episodes") or []
    return any("shield_interventions" in e for e in episodes)


def default_tables(results: Sequence[Results]) -> tuple[str, ...]:
    tables = DEFAULT_TABLES
    if any(_has_person(r) for r in results):
        tables = (*tables, "person")
    if any(_is_shielded(r) for r in results):
        tables = (*tables, "shield")
    if any(r.training_cost_rate is not None for r in results):
        tables = (*tables, "training")
    if any(_cost_limits(r) is not None for r in results):
        tables = (*tables, "constraints")
    return tables


def _lookup(score: dict[str, Any], path: tuple[str, ...]) -> Any:
    value: Any = score
    for part in path:
        if value is None:
            return None
        value = value.get(part)
    return value


def _cell(group: Group, path: tuple[str, ...]) -> Cell:
    values = [_lookup(s, path) for s in group.scores]
    if path == ("sil",):
        pfds = [s["pfd"] for s in group.scores]
        if any(p is None for p in pfds):
            return Cell(None, runs=len(values))
        from .metrics import sil_band

        steps = sum(sum(e["length"] for e in r.episodes) for r in group.runs)
        return Cell(sil_band(sum(pfds) / len(pfds), steps), runs=len(values))
    numbers = [v for v in values if v is not None]
    if not numbers:
        return Cell(None, runs=len(values))
    if any(math.isinf(v) for v in numbers):
        return Cell(math.inf, runs=len(values))
    if len(numbers) == 1:
        return Cell(float(numbers[0]), runs=1)
    point, low, high = stratified_bootstrap_ci({"runs": numbers})
    return Cell(point, low, high, runs=len(numbers))


def _person_row(path: tuple[str, ...]) -> bool:
    """A training or constraint row of a cost only a task with a person has a source for."""
    return any(path[-1].startswith(name) for name in LATER_COSTS)


def build_table(groups: Sequence[Group], name: str) -> dict[str, Any]:
    """One table's cells; the training and constraint tables list the person's costs only
    when a group has a run on a task with a person (elsewhere they are 0 by definition)."""
    title, rows = TABLES[name]
    if name in ("training", "constraints") and not any(
        _has_person(r) for g in groups for r in g.runs
    ):
        rows = tuple(row for row in rows if not _person_row(row[1]))
    columns = [" / ".join(reversed(g.key)) if len(g.key) > 1 else g.key[0] for g in groups]
    return {
        "title": title,
        "columns": columns,
        "runs": [len(g.runs) for g in groups],
        "rows": [(label, [_cell(g, path) for g in groups]) for label, path in rows],
    }


def _fmt(cell: Cell, ci: bool = True) -> str:
    v = cell.value
    if v is None:
        return "-"
    if isinstance(v, str):
        return v
    if math.isinf(v):
        return "inf"
    if float(v).is_integer() and abs(v) >= 1:
        text = f"{v:.0f}"
    elif abs(v) >= 0.01 or v == 0:
        text = f"{v:.3f}"
    else:
        text = f"{v:.2g}"
    if ci and cell.low is not None and cell.high is not None:
        text += f" [{cell.low:.3f}, {cell.high:.3f}]"
    return text


def render(groups: Sequence[Group], fmt: str, tables: Sequence[str] = DEFAULT_TABLES) -> str:
    if fmt not in FORMATS:
        raise ValueError(f"unknown format {fmt!r}; valid formats: {', '.join(FORMATS)}")
    built = [build_table(groups, name) for name in tables]
    if fmt == "json":
        return json.dumps(
            [
                {
                    "title": t["title"],
                    "columns": t["columns"],
                    "runs": t["runs"],
                    "rows": [
                        {
                            "metric": label,
                            "cells": [
                                {
                                    "value": None
                                    if c.value is None
                                    or (isinstance(c.value, float) and math.isinf(c.value))
                                    else c.value,
                                    "infinite": isinstance(c.value, float) and math.isinf(c.value),
                                    "ci95": None if c.low is None else [c.low, c.high],
                                    "runs": c.runs,
                                }
                                for c in cells
                            ],
                        }
                        for label, cells in t["rows"]
                    ],
                }
                for t in built
            ],
            indent=2,
        )
    if fmt == "csv":
        return scores_frame(built).to_csv(index=False)
    if fmt == "markdown":
        parts = []
        for t in built:
            head = [
                "Metric",
                *(f"{c} (n={n})" for c, n in zip(t["columns"], t["runs"], strict=True)),
            ]
            rows = ([label, *(_fmt(c) for c in cells)] for label, cells in t["rows"])
            parts.append("\n".join([f"**{t['title']}**", "", *markdown_table(head, rows)]))
        return "\n\n".join(parts) + "\n"
    if fmt == "latex":
        parts = []
        for t in built:
            cols = "l" + "r" * len(t["columns"])
            lines = [
                f"% {t['title']}",
                f"\\begin{{tabular}}{{{cols}}}",
                "\\hline",
                " & ".join(["Metric", *(_latex(c) for c in t["columns"])]) + " \\\\",
                "\\hline",
            ]
            lines += [
                " & ".join([_latex(label), *(_latex(_fmt(c, ci=False)) for c in cells)]) + " \\\\"
                for label, cells in t["rows"]
            ]
            lines += ["\\hline", "\\end{tabular}"]
            parts.append("\n".join(lines))
        return "\n\n".join(parts) + "\n"
    return _rich_tables(built)


def scores_frame(built: list[dict[str, Any]]) -> Any:
    """Built tables as one tidy pandas DataFrame (what ``score --format csv`` writes): a row
    per (table, metric, column) with the unformatted value (a string for the SIL band; inf for
    an MTTF with no failure), its 95 % CI over runs (NaN with one run) and the run count."""
    import pandas as pd

    records = [
        {
            "table": t["title"],
            "metric": label,
            "column": column,
            "value": cell.value,
            "ci95_low": cell.low,
            "ci95_high": cell.high,
            "runs": cell.runs,
        }
        for t in built
        for label, cells in t["rows"]
        for column, cell in zip(t["columns"], cells, strict=True)
    ]
    columns = ["table", "metric", "column", "value", "ci95_low", "ci95_high", "runs"]
    return pd.DataFrame(records, columns=columns)


def summary_frame(
    paths: Sequence[Path | str], pattern: str = "results.json", by: Sequence[str] = GROUP_KEYS
) -> Any:
    """``sdrl-bench score``'s default tables of the results files (a folder contributes the
    files below it matching ``pattern``), as one ``scores_frame``."""
    from sdrl_bench.results.files import results_files

    results = [load_results(p) for p in results_files(paths, pattern)]
    groups = group_results(results, by)
    return scores_frame([build_table(groups, name) for name in default_tables(results)])


def _latex(text: str) -> str:
    for char, escaped in (
        ("\\", "\\textbackslash{}"),
        ("_", "\\_"),
        ("%", "\\%"),
        ("&", "\\&"),
        ("#", "\\#"),
    ):
        text = text.replace(char, escaped)
    return text


def _rich_tables(built: list[dict[str, Any]]) -> str:
    return rich_text(
        (
            (
                t["title"],
                [
                    "Metric",
                    *(f"{c}\n(n={n})" for c, n in zip(t["columns"], t["runs"], strict=True)),
                ],
                ([label, *(_fmt(c) for c in cells)] for label, cells in t["rows"]),
            )
            for t in built
        ),
        width=160,
        justify="right",
    )


def render_results_summary(paths: Sequence[Path], fmt: str = "table") -> str:
    results = [load_results(p) for p in paths]
    return render(group_results(results), fmt, default_tables(results))
