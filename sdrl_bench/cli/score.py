"""``sdrl-bench score`` and ``sdrl-bench import-authors-csv``."""

from __future__ import annotations

import argparse
from pathlib import Path

from sdrl_bench.cli.commands import help_for
from sdrl_bench.cli.console import console
from sdrl_bench.config.files import atomic_write_json


def _expand(paths: list[str]) -> list[Path]:
    from sdrl_bench.results.files import results_files

    return results_files(paths)


def cmd_score(args: argparse.Namespace) -> None:
    from sdrl_bench.results.model import load_results
    from sdrl_bench.scoring.tables import default_tables, group_results, render

    results = [load_results(p) for p in _expand(args.results)]
    groups = group_results(results, [k.strip() for k in args.by.split(",") if k.strip()])
    tables = args.tables.split(",") if args.tables else default_tables(results)
    text = render(groups, args.format, tables)
    if args.format == "table":
        console.print(text, highlight=False, markup=False)
    else:
        print(text, end="")


def cmd_import(args: argparse.Namespace) -> None:
    from sdrl_bench.scoring.authors import authors_results

    data = authors_results(Path(args.csv), algo=args.algo, rows=args.rows)
    atomic_write_json(Path(args.out), data)
    console.print(f"wrote {len(data['final_evaluation']['episodes'])} episodes to {args.out}")


def cmd_plot(args: argparse.Namespace) -> None:
    from sdrl_bench.results.model import load_results
    from sdrl_bench.scoring.plots import plot_all, plot_task_curves

    if bool(args.results) == bool(args.board):
        raise SystemExit("sdrl-bench plot: give results files or folders, or --board, not both")
    if args.board:
        from sdrl_bench.leaderboard.render import current_official_files

        files = current_official_files(Path(args.board))
        if not files:
            raise SystemExit(f"sdrl-bench plot: {args.board} has no current official entries")
        written = plot_task_curves([load_results(p) for p in files], Path(args.out))
    else:
        written = plot_all([load_results(p) for p in _expand(args.results)], Path(args.out))
    for path in written:
        console.print(f"wrote {path}")


def add_parsers(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    from sdrl_bench.scoring.tables import FORMATS, TABLES

    s = sub.add_parser(
        "score",
        help=help_for("score"),
        description="Score results files (or folders of them).",
    )
    s.add_argument("results", nargs="+", help="results.json files or folders")
    s.add_argument("--format", default="table", help=f"one of {', '.join(FORMATS)}")
    s.add_argument("--by", default="algo,task", help="grouping keys: algo,task")
    s.add_argument("--tables", help=f"subset of {','.join(TABLES)}")
    s.set_defaults(func=cmd_score)

    p = sub.add_parser(
        "plot",
        help=help_for("plot"),
        description="Plot learning curves (mean and CI over seeds), violations by type and "
        "the TCP speed around collisions.",
    )
    p.add_argument("results", nargs="*", help="results.json files or folders")
    p.add_argument(
        "--board",
        metavar="LEADERBOARD",
        help="instead: a leaderboard folder; one figure per task (curves_TASK.png) of its "
        "current official entries' success and cost per episode against env steps",
    )
    p.add_argument("--out", required=True, help="output folder for the PNG files")
    p.set_defaults(func=cmd_plot)

    i = sub.add_parser(
        "import-authors-csv",
        help=help_for("import-authors-csv"),
        description="Convert the authors' published per-episode CSV to a "
        "results file (for sdrl-bench score).",
    )
    i.add_argument("csv", help="the authors' per-episode CSV file")
    i.add_argument("--algo", required=True, help="label, e.g. authors_drl")
    i.add_argument("--rows", type=int, default=437, help="first N rows (paper: 437)")
    i.add_argument("--out", required=True, help="results file to write")
    i.set_defaults(func=cmd_import)
