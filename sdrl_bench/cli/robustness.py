"""``sdrl-bench robustness``: the perturbation suite on saved policies (``run/robustness.py``)."""

from __future__ import annotations

import argparse
from pathlib import Path

from sdrl_bench.cli.commands import help_for
from sdrl_bench.cli.console import console, print_tables


def cmd_robustness(args: argparse.Namespace) -> None:
    from sdrl_bench.run.robustness import HEADER, run_suite, table_rows, write_summary

    sources = [Path(s) for s in args.sources]
    out = Path(args.out) if args.out else sources[0].parent / "robustness"
    report = run_suite(sources, suite=args.suite, episodes=args.episodes, out=out)
    write_summary(report, out / "robustness.json")
    rows = table_rows(report)
    title = (
        f"robustness, suite {args.suite}: {len(sources)} source(s) x {args.episodes} episodes "
        "(mean [95% CI] over sources)"
    )
    print_tables([(title, HEADER, rows)], args.format, markdown_titles=False)
    if args.plot:
        from sdrl_bench.scoring.plots import plot_robustness

        labels = [row.label for row in report.rows]
        success = [[s["success_rate"] for s in report.scores[r.key]] for r in report.rows]
        pfd = [[s["pfd"] or 0.0 for s in report.scores[r.key]] for r in report.rows]
        console.print(f"plot: {plot_robustness(labels, success, pfd, Path(args.plot))}")
    console.print(f"results files and robustness.json: {out}", highlight=False, soft_wrap=True)


def add_parsers(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    from sdrl_bench.config.perturbations import SUITES

    r = sub.add_parser(
        "robustness",
        help=help_for("robustness"),
        description="Evaluate saved policies (one run folder or .onnx per seed) on the nominal "
        "task, under each perturbation of a suite (friction, cube mass, servo gains, action "
        "latency, observation noise) and on the disturbance variant; print one row per "
        "perturbation with success, safe success, safety events and PFD.",
    )
    r.add_argument("sources", nargs="+", help="run folders or exported POLICY.onnx files")
    r.add_argument("--suite", default="standard", choices=sorted(SUITES), help="perturbation suite")
    r.add_argument("--episodes", type=int, default=100, help="episodes per perturbation and source")
    r.add_argument("--out", help="folder for the results files (default: SOURCE/../robustness)")
    r.add_argument(
        "--format", choices=("table", "markdown", "csv"), default="table", help="output format"
    )
    r.add_argument("--plot", metavar="PNG", help="also plot success and PFD per perturbation")
    r.set_defaults(func=cmd_robustness)
