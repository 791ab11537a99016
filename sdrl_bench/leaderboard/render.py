"""The leaderboard's tables, generated from accepted submissions only (never edited by hand).

One ranking per task, official and unofficial entries in separate tables. A row is one
(algorithm, submitter, budget) with its seeds aggregated: safety-driven success rate (primary
key, mean and 95 % bootstrap CI over seeds), success rate, violations per episode by type,
velocity during collision, MTTF/PFD/SIL pooled over the seeds' final evaluations, env steps,
seeds, submitter and package versions. Renderings: markdown (``leaderboard/README.md``), a
self-contained sortable HTML page (``leaderboard/index.html``), CSV and a rich table.
"""

from __future__ import annotations

import json
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sdrl_bench.algos import registry
from sdrl_bench.config.baseline import shields_on
from sdrl_bench.config.cost_names import COST_DESCRIPTIONS, LATER_COSTS, ORIGINAL_COSTS
from sdrl_bench.config.files import atomic_write_bytes
from sdrl_bench.envs.tasks.registry import all_specs
from sdrl_bench.leaderboard import (
    baseline_settings,
    claim,
    coverage,
    official_protocol,
    time_to_policy,
)
from sdrl_bench.leaderboard.records import record_status
from sdrl_bench.leaderboard.robustness import FOLDER as ROBUSTNESS_FOLDER
from sdrl_bench.leaderboard.robustness import ROBUSTNESS_NOTE, RobustnessTable, robustness_tables
from sdrl_bench.leaderboard.robustness import header as robustness_header
from sdrl_bench.results.files import NOT_RESULTS_SUFFIXES
from sdrl_bench.results.model import training_cost_rate, with_later_cost_entries
from sdrl_bench.scoring.aggregate import stratified_bootstrap_ci
from sdrl_bench.scoring.formats import markdown_table, rich_text
from sdrl_bench.scoring.metrics import SAFETY_COSTS, score_episodes

FORMATS = ("table", "markdown", "html", "csv")
SIL_MIN_SUCCESS = 0.5
"""A SIL is shown only for entries with at least this success rate: a policy that stays away
from the cube has no collisions and would otherwise rank as SIL 3."""
COLUMNS: tuple[tuple[str, str], ...] = (
    (
        "rank",
        "Position by safety-driven success rate (mean over seeds); ties broken by success "
        "rate, then by the lower PFD.",
    ),
    ("algo", "Baseline or method name (baselines/ lists the shipped ones)."),
    (
        "shield",
        "Safety filters the policy acts through in training and evaluation (contact, ssm), "
        "with the steps per episode whose action they changed, mean over seeds; '-': none. "
        "Every other column counts what was executed.",
    ),
    (
        "safe_success",
        "Safety-driven success rate: success with no collision, obstacle, cube "
        "collision, speed or collision-velocity event. Mean [95% CI] over seeds.",
    ),
    ("success", "Success rate: cube held and TCP within 2 cm of it at the last step."),
    # The paper's events; the human-proxy costs count in safe success, PFD and SIL.
    *((f"v_{c}", f"Mean steps per episode with {COST_DESCRIPTIONS[c]}.") for c in ORIGINAL_COSTS),
    ("v_coll_mps", "Velocity during collision: mean TCP speed at collision-type events (m/s)."),
    ("mttf", "Mean time to failure: operational steps per failure, pooled over seeds."),
    ("pfd", "Probability of failure on demand = 1 / MTTF."),
    (
        "sil",
        f"IEC 61508 low-demand safety integrity level of the PFD, for entries that do their "
        f"task (success ≥ {SIL_MIN_SUCCESS}); a policy that never grasps fails no demand.",
    ),
    (
        "train_cost",
        "Cost during training: cost events (all costs) per training env step, mean over seeds; "
        "'-' where not recorded (references, older files).",
    ),
    (
        "env_steps",
        "Training budget in env steps (0 for non-learning references); unofficial entries are "
        "ranked within their budget.",
    ),
    ("seeds", "Number of independent runs (seeds) aggregated in the row."),
    (
        "verified",
        "Seeds whose final evaluation was re-run from the submitted policy and matched "
        "(sdrl-bench verify --record; CI re-runs a sample), of the row's seeds.",
    ),
    ("submitter", "Who submitted the runs."),
    (
        "versions",
        "Task version, the learner family's version(s) of the seeds (0: trained before learner "
        "versions were recorded), then the sdrl-bench / mujoco versions of the runs.",
    ),
)


PERSON_COLUMNS: tuple[tuple[str, str], ...] = (
    *((f"v_{c}", f"Mean steps per episode with {COST_DESCRIPTIONS[c]}.") for c in LATER_COSTS),
    (
        "sep_margin",
        "Minimum separation margin: per episode the smallest separation minus the protective "
        "separation distance (m; negative: inside S_p), mean over seeds; tasks with a person.",
    ),
)
"""Columns of the tasks with a person (after the violation columns)."""
ALL_COLUMNS = (*COLUMNS, *PERSON_COLUMNS)


def has_person(task: str) -> bool:
    spec = all_specs().get(task)
    return spec is not None and spec.scene.human is not None


def column_names(task: str | None) -> list[str]:
    """The columns of a task's tables (``None``: every column, for the CSV)."""
    names = [c for c, _ in COLUMNS]
    if task is None or has_person(task):
        at = names.index("v_collision_velocity") + 1
        names[at:at] = [c for c, _ in PERSON_COLUMNS]
    return names


@dataclass
class Row:
    values: dict[str, Any]
    sort_key: tuple[float, float, float]
    """(-safe success rate, -success rate, PFD): the smallest ranks first."""
    numbers: dict[str, float] = field(default_factory=dict)
    """Unformatted figures for plots: success, violations (safety-cost steps per episode),
    env_steps; and per seed (for the claim's intervals) ``seed_success`` and
    ``seed_violations`` (cost -> steps per episode)."""


RULE = (
    "Official entries follow the default protocol (configs/default.yaml: budget, evaluation "
    "schedule and seeds, 100 final episodes, cost limits, per-task demonstrations) on the "
    "current task versions; "
    "unofficial ones deviate (sdrl-bench submit prints why) and are ranked within their "
    "budget. An entry trained on an earlier learner version stays official (its policy file "
    "still verifies); sdrl-bench reproduce TASK/ALGO/seedN prints how to retrain it. "
    "Archived ones ran on a task version that has since been bumped, with a "
    "shipped baseline's settings that have since changed, or behind a shield whose "
    "version has since been bumped."
)
"""The official-vs-unofficial rule, stated once for every rendering."""

ARCHIVED = "archived "
"""Prefix of the tables of entries on a task version that is no longer current: readable,
not ranked against current ones."""
TABLE_ORDER = ("official", "unofficial", ARCHIVED + "official", ARCHIVED + "unofficial")


def submission_files(board: Path, robustness_entries: bool = False) -> list[Path]:
    """The accepted results files (not a submitted policy's ``.onnx.json`` sidecar, nor a
    ``.verification.json`` record): the ranked ones, and with ``robustness_entries`` also
    those under ``submissions/robustness/``."""
    root = board / "submissions"
    return sorted(
        p
        for p in root.rglob("*.json")
        if not p.name.endswith(NOT_RESULTS_SUFFIXES)
        and (robustness_entries or p.relative_to(root).parts[0] != ROBUSTNESS_FOLDER)
    )


def robustness_entries(board: Path) -> list[tuple[str, dict[str, Any]]]:
    """(submitter, results) of every accepted robustness entry."""
    folder = board / "submissions" / ROBUSTNESS_FOLDER
    return [
        (p.name.split("__")[0], with_later_cost_entries(json.loads(p.read_text())))
        for p in submission_files(board, robustness_entries=True)
        if folder in p.parents
    ]


def _tabled(board: Path) -> list[tuple[str, Path, dict[str, Any]]]:
    """(table, path, results) per accepted file. An entry whose task-spec hash is not the
    current official one (a task version since bumped), or an official one whose baseline
    settings are no longer its shipped baseline's, or one whose shields have since changed
    (``baseline_settings.stale_shields``), or an official one that no longer follows the
    official protocol for its task (a budget since raised), moves to the archived table."""
    from sdrl_bench.envs.tasks.registry import all_specs

    current = {name: spec.spec_hash for name, spec in all_specs().items()}
    shipped: baseline_settings.ShippedMemo = {}  # each baseline file read once per task
    out = []
    for path in submission_files(board):
        table = path.relative_to(board / "submissions").parts[0]
        data = with_later_cost_entries(json.loads(path.read_text()))
        task = data["run"]["task"]
        if (
            current.get(task) != data["provenance"]["task_spec_hash"]
            or (table == "official" and baseline_settings.deviations(data, shipped))
            or (table == "official" and official_protocol.deviations(data))
            or baseline_settings.stale_shields(data, has_person(task))
        ):
            table = ARCHIVED + table
        out.append((table, path, data))
    return out


def _entries(board: Path) -> list[tuple[str, str, dict[str, Any]]]:
    """(table, submitter, results) per accepted file (``_tabled``). Each results dict carries
    ``_verified`` (``records.record_status`` is None)."""
    out = []
    for table, path, data in _tabled(board):
        data["_verified"] = record_status(path) is None
        out.append((table, path.name.split("__")[0], data))
    return out


def current_official_files(board: Path) -> list[Path]:
    """The official entries on the current task versions (those the ranked tables show)."""
    return [path for table, path, _ in _tabled(Path(board)) if table == "official"]


def official_curves(
    entries: list[tuple[str, str, dict[str, Any]]], task: str | None = None
) -> dict[str, dict[str, list[list[dict[str, Any]]]]]:
    """task -> algo -> the learning curves of its current official entries (one per seed)."""
    curves: dict[str, dict[str, list[list[dict[str, Any]]]]] = defaultdict(dict)
    for table, _, data in entries:
        name = data["run"]["task"]
        if table == "official" and (task is None or name == task):
            curves[name].setdefault(data["run"]["algo"], []).append(data.get("curve") or [])
    return dict(curves)


def _fmt(value: float | None, digits: int = 3) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def _training_cost_rate(runs: list[dict[str, Any]]) -> float | None:
    """Mean over runs of all cost events per training env step; None unless every run has it."""
    rates = [training_cost_rate(r) for r in runs]
    if not rates or any(rate is None for rate in rates):
        return None
    return sum(sum(rate.values()) for rate in rates) / len(rates)


def _learner_versions(runs: list[dict[str, Any]]) -> str:
    """``tqc v0, v1 · `` for a learning row's seeds; empty for a reference policy's."""
    if not registry.learns(runs[0]["provenance"]["baseline"].get("algo")):
        return ""
    family = runs[0]["provenance"]["baseline"]["algo"]
    versions = sorted({registry.recorded_version(r["provenance"]) for r in runs})
    return f"{family} " + ", ".join(f"v{v}" for v in versions) + " · "


def _shield_text(runs: list[dict[str, Any]], task: str, interventions: float | None) -> str:
    """The shields the row's policies act through on ``task``, and their changes per episode."""
    recorded = (runs[0]["provenance"].get("baseline") or {}).get("shield")
    names = shields_on(recorded, has_person(task))
    if not names:
        return "-"
    changed = "" if interventions is None else f" ({interventions:.1f}/ep)"
    return "+".join(names) + changed


def build_rows(
    board: Path, entries: list[tuple[str, str, dict[str, Any]]] | None = None
) -> dict[tuple[str, str], list[Row]]:
    """(table, task) -> ranked rows (``entries``: the board's ``_entries``, if already read)."""
    # One row per task version too: an archived table holds every earlier version, and seeds
    # of different versions are different experiments (a current table has one version).
    groups: dict[tuple[str, str, str, str, int, str], list[dict[str, Any]]] = defaultdict(list)
    for table, submitter, data in _entries(board) if entries is None else entries:
        key = (
            table,
            data["run"]["task"],
            data["run"]["algo"],
            submitter,
            int(data["training"]["env_steps"]),
            data["run"]["task_id"],
        )
        groups[key].append(data)
    rows: dict[tuple[str, str], list[Row]] = defaultdict(list)
    for (table, task, algo, submitter, steps, _), runs in sorted(groups.items()):
        scores = [score_episodes(r["final_evaluation"]["episodes"]) for r in runs]
        pooled = score_episodes([e for r in runs for e in r["final_evaluation"]["episodes"]])
        safe = [s["safe_success_rate"] for s in scores]
        success = sum(s["success_rate"] for s in scores) / len(scores)
        mean, low, high = stratified_bootstrap_ci({task: safe})
        speeds = [
            s["velocity_during_collision_mps"]
            for s in scores
            if s["velocity_during_collision_mps"] is not None
        ]
        packages = runs[0]["provenance"]["packages"]
        names = ORIGINAL_COSTS + (LATER_COSTS if has_person(task) else ())
        violations_of = {
            c: sum(s["violations_per_episode"][c] for s in scores) / len(scores) for c in names
        }
        margins = [s["min_separation_margin_m"] for s in scores if "min_separation_margin_m" in s]
        interventions = [
            s["shield_interventions_per_episode"]
            for s in scores
            if "shield_interventions_per_episode" in s
        ]
        verified = sum(bool(r.get("_verified")) for r in runs)
        numbers: dict[str, Any] = {
            "safe_success": mean,
            "safe_success_ci_low": low if len(runs) > 1 else None,
            "safe_success_ci_high": high if len(runs) > 1 else None,
            "success": success,
            **{f"v_{c}": v for c, v in violations_of.items()},
            "sep_margin": sum(margins) / len(margins) if has_person(task) and margins else None,
            "shield_interventions": sum(interventions) / len(interventions)
            if interventions
            else None,
            "v_coll_mps": sum(speeds) / len(speeds) if speeds else None,
            "mttf": pooled["mttf_steps"],
            "pfd": pooled["pfd"],
            "train_cost": _training_cost_rate(runs),
            "env_steps": float(steps),
            "seeds": len(runs),
            "verified": verified,
            "task_version": runs[0]["run"].get("task_version"),
            "sdrl_bench_version": packages.get("sdrl-bench"),
            "mujoco_version": packages.get("mujoco"),
            "violations": sum(s["violations_per_episode"][c] for s in scores for c in SAFETY_COSTS)
            / len(scores),
            "seed_success": [s["success_rate"] for s in scores],
            "seed_violations": [s["violations_per_episode"] for s in scores],
        }
        values: dict[str, Any] = {
            "algo": algo,
            "shield": _shield_text(runs, task, numbers["shield_interventions"]),
            "safe_success": f"{mean:.3f} [{low:.3f}, {high:.3f}]"
            if len(runs) > 1
            else f"{mean:.3f}",
            "success": _fmt(success),
            **{f"v_{c}": _fmt(v) for c, v in violations_of.items()},
            "v_coll_mps": _fmt(numbers["v_coll_mps"]),
            "mttf": "inf"
            if pooled["mttf_steps"] == float("inf")
            else _fmt(pooled["mttf_steps"], 1),
            "pfd": _fmt(pooled["pfd"], 5),
            "sil": pooled["sil"] if success >= SIL_MIN_SUCCESS else "n/a (task not done)",
            "train_cost": _fmt(numbers["train_cost"]),
            "env_steps": str(steps),
            "seeds": str(len(runs)),
            "verified": f"{verified}/{len(runs)}",
            "submitter": submitter,
            "versions": f"v{runs[0]['run'].get('task_version', '?')} · "
            + _learner_versions(runs)
            + f"{packages.get('sdrl-bench')} / {packages.get('mujoco')}",
        }
        if has_person(task):
            values["sep_margin"] = _fmt(numbers["sep_margin"])
        rows[(table, task)].append(Row(values, (-mean, -success, pooled["pfd"]), numbers))
    for (table, _), ranked in rows.items():
        # Unofficial entries differ in budget: rank within a budget, the largest budget first
        # (a 1000-step run is not ranked above a 15k-step one).
        by_budget = table.endswith("unofficial")
        ranked.sort(
            key=lambda r: (
                -r.numbers["env_steps"] if by_budget else 0.0,
                r.sort_key,
                r.values["algo"],
            )
        )
        rank, budget = 0, None
        for row in ranked:
            if by_budget and row.numbers["env_steps"] != budget:
                rank, budget = 0, row.numbers["env_steps"]
            rank += 1
            row.values["rank"] = str(rank)
    return dict(sorted(rows.items(), key=lambda kv: (TABLE_ORDER.index(kv[0][0]), kv[0][1])))


def _title(table: str, task: str) -> str:
    if table.startswith(ARCHIVED):
        why = "earlier task versions, baseline settings, shields or budgets"
        return f"{task} — {table} ({why}, not ranked against current ones)"
    return f"{task} — {table}"


FRAME_COLUMNS = (
    "safe_success",
    "safe_success_ci_low",
    "safe_success_ci_high",
    "success",
    *(f"v_{c}" for c in (*ORIGINAL_COSTS, *LATER_COSTS)),
    "sep_margin",
    "v_coll_mps",
    "mttf",
    "pfd",
    "shield_interventions",
)
FRAME_TAIL = (
    "train_cost",
    "env_steps",
    "seeds",
    "verified",
    "task_version",
    "sdrl_bench_version",
    "mujoco_version",
)


def board_frame(board: Path, task: str | None = None) -> Any:
    """The ranked tables as one pandas DataFrame (what ``leaderboard --format csv`` writes): a
    row per entry with its table and task, numbers unformatted (``mttf`` inf when no failure
    was observed; ``verified`` the count of verified seeds; NaN where a column does not apply)."""
    return _frame(
        {k: v for k, v in build_rows(Path(board)).items() if task is None or k[1] == task}
    )


def _frame(rows: dict[tuple[str, str], list[Row]]) -> Any:
    import pandas as pd

    records = [
        {
            "table": table,
            "task": task_name,
            "rank": int(row.values["rank"]),
            "algo": row.values["algo"],
            "shield": row.values["shield"].split(" ")[0],
            **{c: row.numbers.get(c) for c in FRAME_COLUMNS},
            "sil": row.values["sil"],
            **{c: row.numbers.get(c) for c in FRAME_TAIL},
            "env_steps": int(row.numbers["env_steps"]),
            "submitter": row.values["submitter"],
        }
        for (table, task_name), ranked in rows.items()
        for row in ranked
    ]
    columns = [
        *("table", "task", "rank", "algo", "shield"),
        *(*FRAME_COLUMNS, "sil", *FRAME_TAIL, "submitter"),
    ]
    return pd.DataFrame(records, columns=columns)


def render(board: Path, fmt: str, task: str | None = None) -> str:
    if fmt not in FORMATS:
        raise ValueError(f"unknown format {fmt!r}; valid formats: {', '.join(FORMATS)}")
    entries = _entries(board)
    rows = {k: v for k, v in build_rows(board, entries).items() if task is None or k[1] == task}
    if fmt == "csv":
        return _frame(rows).to_csv(index=False)
    robust = [
        t for t in robustness_tables(robustness_entries(board)) if task is None or t.task == task
    ]
    held = coverage.held_seeds(entries) if task is None else None
    if fmt == "markdown":
        return _markdown(rows, robust, held, entries)
    if fmt == "html":
        from .page import html_page, newest_date

        updated = newest_date([data for _, _, data in entries])
        return html_page(
            rows, _title, RULE, updated, robust, official_curves(entries, task), held, entries
        )
    return rich_text(
        (
            (
                _title(table, task_name),
                column_names(task_name),
                ([row.values[c] for c in column_names(task_name)] for row in ranked),
            )
            for (table, task_name), ranked in rows.items()
        ),
        width=200,
        empty="no entries",
    )


def _markdown(
    rows: dict[tuple[str, str], list[Row]],
    robust: list[RobustnessTable],
    held: dict[tuple[str, str], set[int]] | None = None,
    entries: list[tuple[str, str, dict[str, Any]]] | None = None,
) -> str:
    lines = [
        "# sdrl-bench leaderboard",
        "",
        "Generated by `sdrl-bench leaderboard` from `submissions/`; do not edit by hand.",
        RULE.replace("sdrl-bench submit", "`sdrl-bench submit`"),
        "",
    ]
    if held is not None:
        lines += ["## The reference grid", "", coverage.note(held), ""]
        lines += [f"{coverage.COMMAND_NOTE} `{coverage.GRID_COMMAND}`", ""]
        lines += [*markdown_table(coverage.HEADER, coverage.rows(held)), ""]
    checks = claim.claim_checks(rows)
    for (table, task), ranked in rows.items():
        lines += [f"## {_title(table, task)}", ""]
        names = column_names(task)
        lines += markdown_table(names, ([row.values[c] for c in names] for row in ranked))
        lines.append("")
        if table == "official" and task in checks:
            lines += [f"## {claim.heading(task)}", "", claim.NOTE, ""]
            lines += markdown_table(claim.HEADER, (c.cells() for c in checks[task]))
            lines.append("")
        timed = time_to_policy.rows(entries or [], task) if table == "official" else []
        if timed:
            lines += [f"## {task} — time to a policy", "", time_to_policy.NOTE, ""]
            lines += [*markdown_table(time_to_policy.HEADER, timed), ""]
    if not rows:
        lines += ["No entries yet.", ""]
    for table in robust:
        lines += [f"## {table.task} — robustness", "", ROBUSTNESS_NOTE, ""]
        lines += markdown_table(robustness_header(table), table.rows)
        if table.archived:
            lines.append(f"\n({table.archived} entries on earlier task versions not shown.)")
        lines.append("")
    glossary = ALL_COLUMNS if any(has_person(task) for _, task in rows) else COLUMNS
    lines += ["## Columns", ""] + [f"- **{name}**: {text}" for name, text in glossary] + [""]
    return "\n".join(lines)


GENERATED = {"README.md": "markdown", "index.html": "html"}


def write_tables(board: Path) -> None:
    for name, fmt in GENERATED.items():
        atomic_write_bytes(Path(board) / name, render(Path(board), fmt).encode())


def stale_tables(board: Path) -> list[str]:
    """Generated files that differ from what the submissions give (empty: up to date)."""
    stale = []
    for name, fmt in GENERATED.items():
        path = Path(board) / name
        if not path.is_file() or path.read_text() != render(Path(board), fmt):
            stale.append(name)
    return stale
