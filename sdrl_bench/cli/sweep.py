"""``sdrl-bench sweep``: a grid of runs with a live status table, then the grid's score tables."""

from __future__ import annotations

import argparse
import os
import signal
from pathlib import Path
from typing import Any

from rich.live import Live
from rich.table import Table

from sdrl_bench.cli.commands import help_for
from sdrl_bench.cli.console import console

STATUS_STYLE = {
    "queued": "dim",
    "running": "cyan",
    "retrying": "yellow",
    "done": "green",
    "cached": "green",
    "failed": "bold red",
}


def _table(runs: list[Any], elapsed_s: float) -> Table:
    table = Table(title=f"sweep: {len(runs)} runs, {elapsed_s:.0f} s", title_justify="left")
    for column in ("task", "algo", "seed", "status", "steps", "try", "ETA"):
        table.add_column(column)
    total = sum(r.total_steps for r in runs)
    done = sum(min(r.steps_done, r.total_steps) for r in runs)
    rate = done / elapsed_s if elapsed_s > 0 else 0.0
    for r in runs:
        left = max(r.total_steps - r.steps_done, 0)
        eta = (
            "-" if r.status in ("done", "cached", "failed") or rate == 0 else f"{left / rate:.0f} s"
        )
        style = STATUS_STYLE.get(r.status, "")
        table.add_row(
            r.task,
            r.algo,
            str(r.seed),
            f"[{style}]{r.status}",
            f"{r.steps_done}/{r.total_steps}",
            str(r.attempts),
            eta,
        )
    table.caption = f"{done}/{total} env steps"
    return table


def cmd_sweep(args: argparse.Namespace) -> None:
    from sdrl_bench.cli.run import parse_sets
    from sdrl_bench.scoring.tables import render_results_summary
    from sdrl_bench.sweep import SweepSpec, parse_seeds, run_sweep
    from sdrl_bench.sweep.backends import make_backend
    from sdrl_bench.sweep.grid import expand_grid, load_sweep

    if args.spec:
        spec = load_sweep(Path(args.spec))
    else:
        if not (args.algos and args.tasks and args.seeds):
            raise ValueError("give --algos, --tasks and --seeds, or --spec FILE")
        spec = SweepSpec(
            algos=tuple(a.strip() for a in args.algos.split(",") if a.strip()),
            tasks=tuple(t.strip() for t in args.tasks.split(",") if t.strip()),
            seeds=parse_seeds(args.seeds),
            config=args.config,
            steps=args.steps,
            overrides=parse_sets(args.set),
            retries=args.retries,
        )
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    runs = expand_grid(spec, Path(args.out))  # every name checked before a backend starts
    backend = make_backend(args.backend, workers, args.address)

    def stop(signum: int, frame: object) -> None:
        raise KeyboardInterrupt  # SIGTERM stops the sweep like Ctrl-C

    # Installed explicitly: a process started in the background by a non-interactive shell
    # inherits SIGINT ignored, and Python then never raises KeyboardInterrupt.
    signal.signal(signal.SIGINT, stop)
    signal.signal(signal.SIGTERM, stop)
    try:
        with Live(_table([], 0.0), console=console, refresh_per_second=2) as live:
            result = run_sweep(
                spec,
                Path(args.out),
                backend,
                reporter=lambda runs, t: live.update(_table(runs, t)),
                runs=runs,
            )
    except KeyboardInterrupt:
        # Ctrl-C reaches every local run too: each checkpoints and stops (see `run`).
        console.print(
            "interrupted; finished runs are kept and interrupted ones resume from their "
            "checkpoints: re-run the same sdrl-bench sweep command to continue",
            soft_wrap=True,
        )
        raise SystemExit(130) from None
    for run in result.failed:
        console.print(f"[bold red]failed:[/] {run.name}: {run.error}", highlight=False)
    done = [r.out / "results.json" for r in result.done]
    if done:
        console.print(render_results_summary(done), highlight=False, markup=False)
    console.print(
        f"{len(result.done)} done, {len(result.failed)} failed; "
        f"ready to submit: {result.submit_dir}"
    )
    if result.failed:
        raise SystemExit(1)


def add_parsers(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "sweep",
        help=help_for("sweep"),
        description="Run a grid of runs locally or on Ray; re-running skips "
        "finished runs and resumes interrupted ones.",
    )
    p.add_argument("--algos", help="comma-separated baselines")
    p.add_argument("--tasks", help="comma-separated tasks")
    p.add_argument("--seeds", help="e.g. 0-4 or 0,2,5")
    p.add_argument("--config", default="default", help="run protocol of every run")
    p.add_argument("--steps", type=int, help="training budget in env steps (overrides config)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override protocol.*, baseline.* or task.* fields of every run",
    )
    p.add_argument("--spec", help="sweep spec file (configs/sweeps/*.yaml) instead of flags")
    p.add_argument("--out", default="runs/sweep", help="root folder of the grid's runs")
    p.add_argument("--backend", default="local", help="local | ray")
    p.add_argument("--workers", type=int, help="concurrent runs (default: CPU cores)")
    p.add_argument("--address", help="Ray cluster: auto or ray://HOST:PORT (ray backend)")
    p.add_argument("--retries", type=int, default=1, help="re-runs of a failed run")
    p.set_defaults(func=cmd_sweep)
