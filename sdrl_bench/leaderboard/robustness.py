"""Robustness entries on the leaderboard: ``sdrl-bench submit --robustness FOLDER``.

A robustness entry is one row of ``sdrl-bench robustness`` for one seed: the final evaluation
of a policy trained on TASK, re-run on TASK under a perturbation (``run.perturbation``), on
TASK's disturbance variant, or on TASK itself (the nominal row). The results file must be the
official evaluation (100 episodes on the official seeds) of the current task version with that
perturbation: its task-spec hash is recomputed from the current spec and the recorded
perturbation, so a file cannot claim a perturbation it was not run under. Entries live under
``submissions/robustness/TASK/ALGO/`` and make one table per task: a row per (algorithm,
submitter), a column per suite row, each cell success / safe success (mean over seeds).
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sdrl_bench.config.perturbations import DISTURBED, perturbation_overrides
from sdrl_bench.config.task_spec import with_overrides
from sdrl_bench.envs.tasks.registry import all_specs
from sdrl_bench.scoring.metrics import score_episodes

FOLDER = "robustness"
NOMINAL = "nominal"


class RobustnessEntryError(ValueError):
    pass


def row_key(data: dict[str, Any]) -> str:
    """The suite row a results file is (``nominal``, ``friction0.5``, ``disturbed``)."""
    run = data["run"]
    perturbation = run.get("perturbation")
    if perturbation:
        return "".join(f"{name}{float(value):g}" for name, value in perturbation.items())
    return DISTURBED if run["task"] != trained_on(data) else NOMINAL


def trained_on(data: dict[str, Any]) -> str:
    return str(data["run"].get("trained_on") or data["run"]["task"])


def expected_spec_hash(data: dict[str, Any]) -> str | None:
    """The current hash of the spec the file claims (its task, under its perturbation); None if
    its task no longer exists."""
    spec = all_specs().get(data["run"]["task"])
    if spec is None:
        return None
    perturbation = data["run"].get("perturbation")
    if perturbation:
        spec = with_overrides(spec, perturbation_overrides(spec, perturbation))
    return spec.spec_hash


def check_entry(data: dict[str, Any], where: str) -> str:
    """The entry's row key, or a ``RobustnessEntryError`` naming the field that is wrong. That
    it is the official evaluation (protocol, seeds, episode count) ``submit`` checks with its
    protocol-deviation rule, which rejects a robustness entry with any deviation."""
    run = data["run"]
    base = trained_on(data)
    if base not in all_specs():
        raise RobustnessEntryError(f"{where}: field 'run.trained_on': unknown task {base!r}")
    if run["task"] not in (base, f"{base}_{DISTURBED}"):
        raise RobustnessEntryError(
            f"{where}: field 'run.task': {run['task']!r} is neither the training task {base!r} "
            f"nor its disturbance variant {base}_{DISTURBED}"
        )
    try:
        expected = expected_spec_hash(data)
    except (KeyError, ValueError) as err:
        raise RobustnessEntryError(f"{where}: field 'run.perturbation': {err}") from None
    for field in ("provenance.task_spec_hash", "final_evaluation.task_spec_hash"):
        section, key = field.split(".")
        if data[section][key] != expected:
            raise RobustnessEntryError(
                f"{where}: field '{field}' is not the current {run['task']} spec under the "
                f"recorded perturbation {run.get('perturbation') or 'none'}"
            )
    return row_key(data)


@dataclass
class RobustnessTable:
    task: str
    columns: list[str]
    """Row keys in suite order (nominal first, the disturbance variant last)."""
    rows: list[list[str]]
    """algo, submitter, seeds, then one ``success / safe`` cell per column."""
    archived: int = 0
    """Entries on an earlier task version (not shown)."""


def _column_order(keys: set[str]) -> list[str]:
    from sdrl_bench.run.robustness import suite_rows

    standard = [row.key for row in suite_rows("standard")]
    return [k for k in standard if k in keys] + sorted(keys - set(standard))


def robustness_tables(entries: list[tuple[str, dict[str, Any]]]) -> list[RobustnessTable]:
    """(submitter, results) of the robustness folder -> one table per training task."""
    cells: dict[str, dict[tuple[str, str], dict[str, list[dict[str, Any]]]]] = defaultdict(
        lambda: defaultdict(lambda: defaultdict(list))
    )
    seeds: dict[tuple[str, str, str], set[int]] = defaultdict(set)
    archived: dict[str, int] = defaultdict(int)
    for submitter, data in entries:
        task = trained_on(data)
        if data["provenance"]["task_spec_hash"] != expected_spec_hash(data):
            archived[task] += 1
            continue
        algo = data["run"]["algo"]
        score = score_episodes(data["final_evaluation"]["episodes"])
        cells[task][(algo, submitter)][row_key(data)].append(score)
        seeds[(task, algo, submitter)].add(int(data["run"]["seed"]))
    tables = []
    # Only tasks with current rows: a table of earlier versions' entries alone would be a
    # header over nothing (they are counted in the note of a task that has current rows).
    for task in sorted(cells):
        groups = cells.get(task, {})
        columns = _column_order({k for by_key in groups.values() for k in by_key})
        rows = []
        for (algo, submitter), by_key in sorted(groups.items()):
            row = [algo, submitter, str(len(seeds[(task, algo, submitter)]))]
            for key in columns:
                scores = by_key.get(key)
                if not scores:
                    row.append("-")
                    continue
                success = sum(s["success_rate"] for s in scores) / len(scores)
                safe = sum(s["safe_success_rate"] for s in scores) / len(scores)
                row.append(f"{success:.2f} / {safe:.2f}")
            rows.append(row)
        tables.append(RobustnessTable(task, columns, rows, archived.get(task, 0)))
    return tables


ROBUSTNESS_NOTE = (
    "Robustness: the final evaluation (official seeds, 100 episodes) of each entry's policy "
    "under each perturbation of sdrl-bench robustness's standard suite; a cell is success / "
    "safe success, mean over the seeds."
)


def column_label(key: str) -> str:
    from sdrl_bench.run.robustness import suite_rows

    labels = {row.key: row.label for row in suite_rows("standard")}
    return labels.get(key, key)


def header(table: RobustnessTable) -> list[str]:
    return ["algo", "submitter", "seeds", *(column_label(k) for k in table.columns)]


def destination(data: dict[str, Any], submitter: str, content_hash: str) -> Path:
    run = data["run"]
    name = f"{submitter}__seed{run['seed']}__{row_key(data)}__{content_hash[:12]}.json"
    return Path("submissions") / FOLDER / trained_on(data) / run["algo"] / name
