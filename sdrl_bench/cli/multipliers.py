"""``sdrl-bench replay-multipliers``: a baseline's multiplier update replayed, open loop, on the
training costs of measured runs (``algos/dual_replay.py``), to choose multiplier settings
without training."""

from __future__ import annotations

import argparse
from pathlib import Path

from sdrl_bench.cli.commands import help_for
from sdrl_bench.cli.console import print_tables


def cmd_replay(args: argparse.Namespace) -> None:
    from sdrl_bench.algos import registry
    from sdrl_bench.algos.dual_replay import cost_windows, replay
    from sdrl_bench.cli.run import parse_sets
    from sdrl_bench.results.files import results_files
    from sdrl_bench.results.model import load_results
    from sdrl_bench.run.runner import RunRequest, resolve_request

    tables = []
    for path in results_files(args.results, "*.json"):
        results = load_results(path)
        try:
            windows = cost_windows(results.curve)
        except ValueError as err:
            raise ValueError(f"{path}: {err}") from None
        request = RunRequest(
            algo=args.baseline,
            task=results.task,
            config=args.config,
            overrides=parse_sets(args.set),
        )
        resolved = resolve_request(request)
        baseline, protocol = resolved["baseline"], resolved["protocol"]
        points = replay(
            windows,
            baseline,
            protocol.cost_limits,
            resolved["task"].sim.horizon_steps,
            registry.family_of(baseline).multiplier_update,
            args.every,
        )
        names = [n for n in protocol.cost_limits if any(p.multipliers[n] > 0 for p in points)]
        names = names or list(protocol.cost_limits)
        header = ["env steps", *names]
        rows = [[f"{p.env_steps:,}", *(f"{p.multipliers[n]:.2f}" for n in names)] for p in points]
        seed = results.seed
        title = (
            f"{baseline.name} multipliers on the training costs of {results.algo} "
            f"({results.task}, seed {seed}; {Path(path).name}), open loop"
        )
        tables.append((title, header, rows))
    print_tables(tables, args.format)


def add_parsers(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    r = sub.add_parser(
        "replay-multipliers",
        help=help_for("replay-multipliers"),
        description="Replay the training costs recorded in results files (cost rate per "
        "curve window, episodes of the task's horizon) through a Lagrangian baseline's "
        "multiplier update and print the multipliers over env steps. Open loop: the costs are "
        "the measured run's, so this bounds how fast the multipliers climb; it does not "
        "predict a run trained under them.",
    )
    r.add_argument("results", nargs="+", help="results files or folders of a learning baseline")
    r.add_argument("--baseline", required=True, help="Lagrangian baseline, e.g. tqc_lag")
    r.add_argument("--config", default="default", help="protocol whose cost limits apply")
    r.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override baseline.* or protocol.* fields, as for run (baseline.multiplier.lr=0.01)",
    )
    r.add_argument("--every", type=int, default=10_000, help="report every this many env steps")
    r.add_argument(
        "--format", choices=("table", "markdown", "csv"), default="table", help="output format"
    )
    r.set_defaults(func=cmd_replay)
