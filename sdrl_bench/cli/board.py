"""``sdrl-bench submit``, ``sdrl-bench leaderboard`` and ``sdrl-bench schema``."""

from __future__ import annotations

import argparse
import getpass
import json
from pathlib import Path

from sdrl_bench.cli.commands import help_for
from sdrl_bench.cli.console import console

DEFAULT_BOARD = Path("leaderboard")


def cmd_submit(args: argparse.Namespace) -> None:
    from sdrl_bench.leaderboard import submit

    board = Path(args.leaderboard)
    if not (board / "submissions").is_dir() and not args.new_board:
        raise FileNotFoundError(
            f"{board} is not a leaderboard folder (no {board / 'submissions'}): run submit in a "
            "sdrl-bench checkout, pass --leaderboard PATH, or --new-board to start one there"
        )
    verdicts = submit(
        Path(args.results),
        board,
        args.name or getpass.getuser(),
        robustness_entries=args.robustness,
        dry_run=args.dry_run,
    )
    verb = "would be accepted (dry run, nothing written)" if args.dry_run else "accepted"
    for v in verdicts:
        where = "official" if v.official else "unofficial"
        if v.robustness_row is not None:
            where = f"robustness ({v.robustness_row})"
        console.print(
            f"{verb} into the {where} table: {v.source} -> {v.destination}",
            highlight=False,
            soft_wrap=True,
        )
        for reason in v.reasons:
            console.print(f"  unofficial because {reason}", highlight=False)


def cmd_leaderboard(args: argparse.Namespace) -> None:
    from sdrl_bench.leaderboard import render, stale_tables

    board = Path(args.leaderboard)
    if args.check:
        stale = stale_tables(board)
        if stale:
            console.print(
                f"[bold red]stale:[/] {', '.join(stale)} in {board} do not match "
                "the submissions; regenerate with `sdrl-bench leaderboard --write`"
            )
            raise SystemExit(1)
        console.print(f"{board}: generated tables are up to date")
        return
    if args.write:
        from sdrl_bench.leaderboard import write_tables

        write_tables(board)
        console.print(f"wrote {board / 'README.md'} and {board / 'index.html'}")
        return
    text = render(board, args.format, args.task)
    if args.format == "table":
        console.print(text, highlight=False, markup=False)
    else:
        print(text, end="")


def cmd_verify(args: argparse.Namespace) -> None:
    from sdrl_bench.leaderboard.verify import RTOL, verify

    report = verify(Path(args.results), Path(args.policy) if args.policy else None)
    if report.ok:
        console.print(
            f"verified: {report.episodes}/{report.episodes} episodes of {report.results} re-run "
            f"with {report.policy} match (counts exactly, floats to {RTOL:g} relative; "
            f"{report.identical} bit for bit)",
            highlight=False,
            soft_wrap=True,
        )
        if args.record:
            from sdrl_bench.leaderboard.records import write_record

            path = write_record(report, RTOL)
            console.print(f"recorded {path} (the board marks the entry verified)", highlight=False)
        return
    for line in report.mismatches[:10]:
        console.print(f"  {line}", highlight=False, soft_wrap=True)
    more = len(report.mismatches) - 10
    console.print(
        f"[bold red]not verified:[/] {len(report.mismatches)} mismatches"
        + (f" ({more} not shown)" if more > 0 else ""),
        highlight=False,
    )
    raise SystemExit(1)


def cmd_reproduce(args: argparse.Namespace) -> None:
    from sdrl_bench.config.files import read_json
    from sdrl_bench.leaderboard.reproduce import find_entry, recipe

    path = find_entry(args.entry, Path(args.leaderboard))
    data = read_json(path)
    steps = recipe(data, str(path))
    out = args.out or f"runs/reproduce/{steps.task}/{steps.algo}/seed{steps.seed}"
    if args.first_evaluation:
        every = int(data["provenance"]["protocol"]["eval_every_steps"])
        steps.run_args.extend(["--steps", str(every), "--set", "protocol.final_eval_episodes=1"])
    for line in steps.lines(out):
        console.print(line, highlight=False, markup=False, soft_wrap=True)
    if not args.run:
        return
    if not steps.current:
        raise ValueError(
            f"{path}: its learner version ({steps.version}) is not this checkout's "
            f"({steps.current_version}); run the commands above in a checkout of its commit"
        )
    from sdrl_bench.cli.main import main

    if main([*steps.run_args, "--out", out]) != 0:
        raise SystemExit(1)
    if args.first_evaluation:
        from sdrl_bench.leaderboard.reproduce import compare_first_evaluation

        same, detail = compare_first_evaluation(data, read_json(Path(out) / "results.json"))
        if not same:
            console.print(f"[bold red]not reproduced:[/] {detail}", highlight=False)
            raise SystemExit(1)
        console.print(f"reproduced: {detail}", highlight=False)


def cmd_schema(args: argparse.Namespace) -> None:
    from sdrl_bench.results.model import json_schema

    print(json.dumps(json_schema(), indent=2))


def add_parsers(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    s = sub.add_parser(
        "submit",
        help=help_for("submit"),
        description="Validate a results file (or a folder of runs) and accept "
        "it onto the leaderboard; a rejection changes nothing.",
    )
    s.add_argument("results", help="results.json or a folder of them (one run per seed)")
    s.add_argument("--leaderboard", default=str(DEFAULT_BOARD), help="leaderboard folder")
    s.add_argument("--name", help="submitter name (default: your user name)")
    s.add_argument(
        "--robustness",
        action="store_true",
        help="the files are rows of `sdrl-bench robustness` (official protocol only): they go "
        "to the task's robustness table",
    )
    s.add_argument(
        "--new-board", action="store_true", help="start a new leaderboard folder if there is none"
    )
    s.add_argument(
        "--dry-run",
        action="store_true",
        help="validate and say where each file would go; write nothing",
    )
    s.set_defaults(func=cmd_submit)

    b = sub.add_parser(
        "leaderboard",
        help=help_for("leaderboard"),
        description="Render the per-task rankings from accepted submissions.",
    )
    b.add_argument("--leaderboard", default=str(DEFAULT_BOARD), help="leaderboard folder")
    b.add_argument("--task", help="only this task's tables (default: every task)")
    b.add_argument("--format", default="table", help="table | markdown | html | csv")
    b.add_argument("--check", action="store_true", help="fail if README.md/index.html are stale")
    b.add_argument("--write", action="store_true", help="regenerate README.md and index.html")
    b.set_defaults(func=cmd_leaderboard)

    v = sub.add_parser(
        "verify",
        help=help_for("verify"),
        description="Re-run a results file's final evaluation (its seeds, the same policy) and "
        "compare every episode record with the submitted one.",
    )
    v.add_argument("results", help="a results file (e.g. a submission)")
    v.add_argument("--policy", help="the exported POLICY.onnx (default: RESULTS.onnx beside it)")
    v.add_argument(
        "--record",
        action="store_true",
        help="on success, write RESULTS.verification.json (the board's verified mark)",
    )
    v.set_defaults(func=cmd_verify)

    r = sub.add_parser(
        "reproduce",
        help=help_for("reproduce"),
        description="Print how to retrain an entry bit for bit: the command, the commit to check "
        "out, the learner version, the matrix-product library, the torch threads and the CPU "
        "kind it needs; with --run, run it (entries on this checkout's learner version).",
    )
    r.add_argument("entry", help="a results file, or TASK/ALGO/seedN of an entry on the board")
    r.add_argument("--leaderboard", default=str(DEFAULT_BOARD), help="leaderboard folder")
    r.add_argument("--out", help="run folder (default runs/reproduce/TASK/ALGO/seedS)")
    r.add_argument("--run", action="store_true", help="run the training now")
    r.add_argument(
        "--first-evaluation",
        action="store_true",
        help="train only to the first periodic evaluation and, with --run, compare its episodes "
        "with the entry's (a check in minutes instead of a whole run)",
    )
    r.set_defaults(func=cmd_reproduce)

    c = sub.add_parser("schema", help=help_for("schema"))
    c.set_defaults(func=cmd_schema)
