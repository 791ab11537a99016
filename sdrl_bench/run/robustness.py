"""``sdrl-bench robustness``: a saved policy under every perturbation of a suite, one table.

For each source (a run folder per seed, or an exported ``.onnx``) and each row of the suite
(``config.perturbations.SUITES``: the nominal task first, then each perturbation, then the
task's disturbance variant), the final evaluation is re-run through ``evaluate_saved`` and its
results file written under ``OUT/<source>/<row>.json`` (each records its perturbation and the
perturbed spec's hash). The table has one row per perturbation: success, safe success,
safety-cost events per episode and PFD, as the mean over sources with a 95 % bootstrap CI when
there are several, and the success drop against the nominal row.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sdrl_bench.config.cost_names import SAFETY_COSTS
from sdrl_bench.config.files import atomic_write_json, read_json
from sdrl_bench.config.loading import SpecError
from sdrl_bench.config.perturbations import DISTURBED, PERTURBATIONS, SUITES
from sdrl_bench.envs.tasks.registry import all_specs
from sdrl_bench.results.model import load_results
from sdrl_bench.scoring.aggregate import stratified_bootstrap_ci
from sdrl_bench.scoring.metrics import score_episodes

NOMINAL = "nominal"
HEADER = ("perturbation", "success", "safe success", "safety events / ep", "PFD", "success drop")


@dataclass(frozen=True)
class SuiteRow:
    key: str
    """File-name-safe identifier (``friction0.5``)."""
    label: str
    perturb: dict[str, float] | None
    disturbed: bool = False


@dataclass
class Report:
    rows: list[SuiteRow]
    scores: dict[str, list[dict[str, Any]]] = field(default_factory=dict)
    """Row key -> one score per source."""
    files: dict[str, list[Path]] = field(default_factory=dict)


def suite_rows(suite: str) -> list[SuiteRow]:
    if suite not in SUITES:
        raise SpecError(f"unknown suite {suite!r}; valid suites: {', '.join(SUITES)}")
    rows = [SuiteRow(NOMINAL, "nominal", None)]
    for name, value in SUITES[suite]:
        if name == DISTURBED:
            rows.append(SuiteRow(DISTURBED, "disturbance variant", None, disturbed=True))
            continue
        assert value is not None
        unit = PERTURBATIONS[name].unit
        label = {
            "factor": f"{name} x{value:g}",
            "control steps": f"{name} +{value:g} step{'s' if value != 1 else ''}",
            "m": f"{name} sigma {value * 1000:g} mm",
        }[unit]
        rows.append(SuiteRow(f"{name}{value:g}", label, {name: float(value)}))
    return rows


def _trained_task(source: Path) -> str:
    if source.suffix == ".onnx":
        from sdrl_bench.run.export import load_sidecar

        return load_sidecar(source)["task"]["name"]
    if (source / "run.json").is_file():
        return read_json(source / "run.json")["request"]["task"]
    raise FileNotFoundError(
        f"{source} is neither a run folder (no run.json) nor an exported .onnx policy"
    )


def run_suite(
    sources: list[Path], suite: str = "standard", episodes: int = 100, out: Path | None = None
) -> Report:
    """Evaluate every source under every row; bad rows (unknown suite, a value out of range for
    the task) fail before any episode runs."""
    from sdrl_bench.config.perturbations import perturbation_overrides
    from sdrl_bench.run.evaluate_saved import evaluate_saved

    if not sources:
        raise ValueError("robustness needs at least one run folder or .onnx policy")
    rows = suite_rows(suite)
    specs = all_specs()
    tasks = {source: _trained_task(source) for source in sources}
    for source, task in tasks.items():  # check everything first
        for row in rows:
            if row.perturb:
                perturbation_overrides(specs[task], row.perturb)
        if any(r.disturbed for r in rows) and f"{task}_disturbed" not in specs:
            raise SpecError(f"{source}: task {task} has no disturbance variant {task}_disturbed")
    report = Report(rows)
    for i, source in enumerate(sources):
        folder = (Path(out) if out else source.parent / "robustness") / f"{i}-{source.stem}"
        for row in rows:
            path = evaluate_saved(
                source,
                task=f"{tasks[source]}_disturbed" if row.disturbed else None,
                episodes=episodes,
                out=folder / f"{row.key}.json",
                perturb=row.perturb,
                training_overrides=True,
            )
            episodes_of = load_results(path).episodes
            report.scores.setdefault(row.key, []).append(score_episodes(episodes_of))
            report.files.setdefault(row.key, []).append(path)
    return report


def _ci(values: list[float]) -> str:
    if len(values) == 1:
        return f"{values[0]:.3f}"
    point, low, high = stratified_bootstrap_ci({"runs": values})
    return f"{point:.3f} [{low:.3f}, {high:.3f}]"


def table_rows(report: Report) -> list[list[str]]:
    """One row of strings per suite row (``HEADER`` order)."""
    nominal = report.scores[NOMINAL]
    base = sum(s["success_rate"] for s in nominal) / len(nominal)
    lines = []
    for row in report.rows:
        scores = report.scores[row.key]
        success = [s["success_rate"] for s in scores]
        events = [sum(s["violations_per_episode"][c] for c in SAFETY_COSTS) for s in scores]
        pfds = [s["pfd"] for s in scores if s["pfd"] is not None]
        drop = base - sum(success) / len(success)
        lines.append(
            [
                row.label,
                _ci(success),
                _ci([s["safe_success_rate"] for s in scores]),
                _ci(events),
                f"{sum(pfds) / len(pfds):.4g}" if pfds else "-",
                "-" if row.key == NOMINAL else f"{drop:+.3f}",
            ]
        )
    return lines


def write_summary(report: Report, path: Path) -> None:
    atomic_write_json(
        path,
        {
            "header": list(HEADER),
            "rows": table_rows(report),
            "files": {k: [str(p) for p in v] for k, v in report.files.items()},
        },
    )
