"""``sdrl-bench run`` and ``sdrl-bench eval``: the runner behind a rich progress display."""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path
from typing import Any

import yaml
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Column

from sdrl_bench.cli.commands import help_for
from sdrl_bench.cli.console import console, counted
from sdrl_bench.config.cost_names import COST_NAMES


def parse_sets(items: list[str]) -> dict[str, Any]:
    """``--set key=value`` pairs; values are YAML (numbers, lists, booleans)."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ValueError(f"--set expects key=value, got {item!r}")
        out[key.strip()] = yaml.safe_load(value)
    return out


SPEED_AFTER_S = 5.0
"""A speed is shown once it is measured over at least this much wall time (s)."""


def format_stats(stats: dict[str, Any]) -> str:
    """Steps/s over the last window, last evaluation's success rate, episode cost and the
    nonzero multipliers."""
    rate = stats["steps_per_s"]
    if stats.get("rate_span_s", SPEED_AFTER_S) < SPEED_AFTER_S or rate <= 0:
        parts = ["measuring speed"]
    else:
        parts = [f"{rate:.1f} steps/s" if rate >= 1 else f"{1 / rate:.1f} s/step"]
    if stats.get("eval_success_rate") is not None:
        parts.append(f"eval success {stats['eval_success_rate']:.2f}")
    if stats.get("episode_cost") is not None:
        parts.append(f"ep cost {stats['episode_cost']:.2f}")
    if stats.get("lambda") is not None:
        lam = ", ".join(
            f"{n}={v:.2f}" for n, v in zip(COST_NAMES, stats["lambda"], strict=True) if v
        )
        parts.append(f"λ: {lam or 'all 0'}")  # no brackets: rich would read them as markup
    return " | ".join(parts)


WARM_UP_S = 10.0
"""The speed behind an ETA is measured over at least this much wall time (s)."""


def eta_text(total: int, steps: int, stats: dict[str, Any]) -> str:
    """``ETA ~12 min`` from the last window's speed; ``ETA after warm-up`` before it is
    measured over ``WARM_UP_S``."""
    rate = stats["steps_per_s"]
    if stats.get("rate_span_s", WARM_UP_S) < WARM_UP_S or rate <= 0:
        return "ETA after warm-up"
    return f"ETA ~{format_duration((total - steps) / rate)}"


def format_duration(seconds: float) -> str:
    """``45 s``, ``12 min``, ``1.4 h``: an estimate, so no false precision."""
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


class ProgressReporter:
    """A live bar on a terminal: steps, ETA and ``format_stats``."""

    def __init__(self, console: Console, total: int, label: str) -> None:
        # Our ETA (the last window's speed), not rich's. Below 120 columns the label (the
        # banner names the run), the bar and the elapsed time go, so that the figures stay whole.
        self.total = total
        wide = console.width >= 120
        columns = [
            *([TextColumn(f"[bold]{label}"), BarColumn()] if wide else []),
            TextColumn("{task.completed}/{task.total}", table_column=Column(no_wrap=True)),
            *([TimeElapsedColumn()] if wide else []),
            TextColumn("{task.fields[eta]}", table_column=Column(no_wrap=True)),
            TextColumn("{task.fields[stats]}"),
        ]
        self.progress = Progress(*columns, console=console, transient=False)
        self.task = self.progress.add_task(label, total=total, stats="", eta="")

    def __enter__(self) -> ProgressReporter:
        self.progress.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.progress.stop()

    def __call__(self, steps: int, stats: dict[str, Any]) -> None:
        self.progress.update(
            self.task,
            completed=steps,
            eta=eta_text(self.total, steps, stats),
            stats=format_stats(stats),
        )


class LineReporter:
    """Plain progress lines for logs (``nohup``, CI, pipes), where a live bar shows nothing
    until the end: one line per ``every_s`` seconds and one after each evaluation."""

    def __init__(self, console: Console, total: int, label: str, every_s: float = 60.0) -> None:
        self.console, self.total, self.label, self.every_s = console, total, label, every_s
        self._last_print = float("-inf")
        self._last_evaluations: Any = None

    def __enter__(self) -> LineReporter:
        return self

    def __exit__(self, *exc: object) -> None:
        return None

    def __call__(self, steps: int, stats: dict[str, Any]) -> None:
        now = time.monotonic()
        evaluated = stats.get("evaluations") != self._last_evaluations
        if not evaluated and now - self._last_print < self.every_s:
            return
        self._last_print, self._last_evaluations = now, stats.get("evaluations")
        eta = eta_text(self.total, steps, stats)
        self.console.print(
            f"{self.label}: {steps}/{self.total} env steps, {eta} | {format_stats(stats)}",
            highlight=False,
            soft_wrap=True,
        )


def cmd_run(args: argparse.Namespace) -> None:
    from sdrl_bench.run.layout import default_run_dir
    from sdrl_bench.run.runner import Run, RunRequest

    if not args.resume and not args.algo:
        raise ValueError("--algo is required (or --resume RUN_DIR)")
    if args.resume and args.steps is not None:
        run = Run.extend(Path(args.resume), args.steps)
    elif args.resume:
        run = Run.resume(Path(args.resume))
        finished = run.dir / "results.json"
        if finished.is_file() and not args.force:
            console.print(
                f"{run.dir} already finished ({finished}); nothing to do. Pass --force to "
                "evaluate it again and rewrite results.json.",
                highlight=False,
                soft_wrap=True,
            )
            _print_summary(finished)
            return
    else:
        req = RunRequest(
            algo=args.algo,
            task=args.task,
            seed=args.seed,
            config=args.config,
            steps=args.steps,
            overrides=parse_sets(args.set),
        )
        out = (
            Path(args.out)
            if args.out
            else default_run_dir(Path("runs"), args.task, args.algo, args.seed)
        )
        run = Run.start(req, out)
    console.print(banner(run, resumed=bool(args.resume)), highlight=False, soft_wrap=True)
    label = f"{run.baseline.name} on {run.task_name} (seed {run.seed})"
    display = ProgressReporter if console.is_terminal else LineReporter
    from sdrl_bench.run.interrupt import RunInterrupted

    try:
        with display(console, run.protocol.total_env_steps, label) as reporter:
            run.reporter = reporter
            path = run.execute()
    except RunInterrupted as stop:
        console.print(str(stop), highlight=False, soft_wrap=True)
        raise SystemExit(130) from None
    console.print(f"results: {path}")
    _print_summary(path)


def banner(run: Any, resumed: bool = False) -> str:
    """What ``run`` is about to do: task, learner, protocol, budget, threads, folder, start."""
    from sdrl_bench.run.layout import checkpoint_steps

    spec, base, proto = run.task_spec, run.baseline, run.protocol
    lines = [
        f"sdrl-bench run: {base.name} on {spec.name} ({spec.id}, task version {spec.version}), "
        f"seed {run.seed}",
        f"  baseline: {base.description} reward {base.reward}, constraint {base.constraint}",
    ]
    from sdrl_bench.algos.registry import family_of, run_demonstrations

    family = family_of(base)
    learner = [f"{base.algo} version {family.version}"]
    kwargs = base.hyperparameters.get("policy_kwargs")
    if kwargs:
        learner += [f"{k} {list(v) if isinstance(v, tuple) else v}" for k, v in kwargs.items()]
    compute = family.compute(dict(base.hyperparameters))
    lines.append(f"  learner: {', '.join(learner)}" + (f"; {compute}" if compute else ""))
    threads = counted(proto.torch_threads, "torch thread")
    if family.learns:
        threads += (
            " (the default)" if proto.torch_threads == 1 else " (asked for; the default is 1)"
        )
    lines.append(
        f"  protocol: {proto.name}, {proto.total_env_steps} env steps, evaluation every "
        f"{proto.eval_every_steps} steps ({counted(proto.eval_episodes, 'episode')}), final "
        f"evaluation {counted(proto.final_eval_episodes, 'episode')}, {threads}"
    )
    demos = run_demonstrations(base, proto)
    if demos is not None:
        source = (
            "the baseline's" if base.demonstrations is not None else "the protocol's, for this task"
        )
        lines.append(
            f"  demonstrations: the {demos.policy} grasp plus noise (sigma {demos.action_noise}) "
            f"acts the first {demos.steps} env steps ({source})"
        )
    checkpoint = run.latest_checkpoint()
    if checkpoint is not None:
        from sdrl_bench.run.checkpoint import EPISODE_FILE

        how = (
            "the episode in progress continues"
            if (checkpoint / EPISODE_FILE).is_file()
            else "no episode state in the checkpoint: a new episode starts, not the uninterrupted"
            " run"
        )
        start = f"resuming from step {checkpoint_steps(checkpoint)} ({checkpoint.name}; {how})"
    elif resumed:
        start = "no checkpoint yet: starting from step 0"
    else:
        start = "starting from step 0"
    lines.append(f"  run folder: {run.dir}; {start}")
    from sdrl_bench.run.runner import CHUNK_STEPS

    rollout = family.collection_steps(base.hyperparameters)
    within = (  # an on-policy learner collects a whole rollout in each chunk
        f"after its rollout ({rollout} env steps at most)"
        if rollout > CHUNK_STEPS
        else f"within {CHUNK_STEPS} env steps"
    )
    lines.append(f"  Ctrl-C stops {within} and writes a checkpoint the run resumes from exactly.")
    return "\n".join(lines)


def _print_summary(path: Path) -> None:
    from sdrl_bench.scoring.tables import render_results_summary

    console.print(render_results_summary([path]), highlight=False)


def cmd_eval(args: argparse.Namespace) -> None:
    from sdrl_bench.config.baseline import parse_shields
    from sdrl_bench.config.perturbations import parse_perturbations
    from sdrl_bench.run.evaluate_saved import evaluate_saved

    path = evaluate_saved(
        Path(args.source),
        task=args.task,
        episodes=args.episodes,
        out=Path(args.out) if args.out else None,
        video=args.video,
        perturb=parse_perturbations(args.perturb) if args.perturb else None,
        shield=parse_shields(args.shield) if args.shield else (),
    )
    if args.video:
        console.print(f"video: {args.video}", highlight=False, soft_wrap=True)
    console.print(f"results: {path}")
    _print_summary(path)


def cmd_export(args: argparse.Namespace) -> None:
    from sdrl_bench.run.export import export_policy

    policy, sidecar = export_policy(Path(args.source), Path(args.out), args.format)
    size_kb = policy.stat().st_size / 1024
    console.print(f"policy: {policy} ({size_kb:.0f} KiB)\nsidecar: {sidecar}", highlight=False)


def cmd_curve(args: argparse.Namespace) -> None:
    from rich.table import Table

    from sdrl_bench.run.curve import load_curve

    curve = load_curve(Path(args.run_dir))
    if args.format == "csv":
        writer = csv.writer(sys.stdout, lineterminator="\n")
        writer.writerow(
            ["env_steps", "successes", "episodes", "mean_return", "mean_cost", *COST_NAMES]
        )
        for p in curve.points:
            costs = (p.costs[n] for n in COST_NAMES)
            writer.writerow(
                [p.env_steps, p.successes, p.episodes, p.mean_return, p.mean_cost, *costs]
            )
        return
    state = "finished" if curve.finished else "in progress, last checkpoint"
    table = Table(
        title=f"{args.run_dir}: {state} at {curve.env_steps} env steps", title_justify="left"
    )
    for column in ("env steps", "success", "return", "ep cost", *COST_NAMES):
        table.add_column(column, justify="right")
    for p in curve.points:
        table.add_row(
            str(p.env_steps),
            f"{p.successes}/{p.episodes}",
            f"{p.mean_return:.1f}",
            f"{p.mean_cost:.2f}",
            *(f"{p.costs[n]:.2f}" for n in COST_NAMES),
        )
    console.print(table)
    if curve.train_s:
        rate = curve.env_steps / curve.train_s
        console.print(f"training time {curve.train_s / 3600:.2f} h ({rate:.1f} env steps/s)")
    if curve.multipliers is not None:
        lam = ", ".join(f"{n}={v:.3g}" for n, v in zip(COST_NAMES, curve.multipliers, strict=True))
        console.print(f"multipliers: {lam}", highlight=False)


def add_parsers(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    from sdrl_bench.config.baseline import baseline_names
    from sdrl_bench.config.protocol import protocol_names

    p = sub.add_parser(
        "run",
        help=help_for("run"),
        description="Train a baseline on a task under a run protocol.",
    )
    p.add_argument("--algo", help=f"baseline: {', '.join(baseline_names())}")
    p.add_argument("--task", default="grasp", help="task name or Gymnasium id")
    p.add_argument("--seed", type=int, default=0, help="training seed (env, learner, torch)")
    p.add_argument("--steps", type=int, help="training budget in env steps (overrides config)")
    p.add_argument("--config", default="default", help=f"protocol: {', '.join(protocol_names())}")
    p.add_argument("--out", help="run folder (default runs/TASK/ALGO/seedS); never overwritten")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override protocol.*, baseline.* or task.* fields",
    )
    p.add_argument(
        "--resume",
        metavar="RUN_DIR",
        help="continue an interrupted run; with --steps N, extend a run to N env steps",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="with --resume on a finished run: evaluate again and rewrite results.json",
    )
    p.set_defaults(func=cmd_run)

    e = sub.add_parser(
        "eval",
        help=help_for("eval"),
        description="Evaluate a run folder or checkpoint on a task.",
    )
    e.add_argument("source", help="run folder, checkpoint folder, or exported POLICY.onnx")
    e.add_argument("--task", help="task (default: the run's task), e.g. its disturbance variant")
    e.add_argument(
        "--episodes", type=int, default=100, help="episodes, on the protocol's evaluation seeds"
    )
    e.add_argument("--out", help="results file (default SOURCE/eval-TASK[-PERTURBATIONS].json)")
    e.add_argument(
        "--perturb",
        metavar="NAME=VALUE[,...]",
        help="sim-to-real perturbations: friction, cube_mass, servo_gain (factors), latency "
        "(control steps), obs_noise (m); e.g. friction=0.5,latency=1",
    )
    e.add_argument(
        "--shield",
        metavar="NAME[,...]",
        help="act behind these safety filters too: contact (reduced speed before contact, "
        "no pushing into the workcell), ssm (speed and separation near a person), "
        "joint_speed (a step too fast for a joint shortened to the limit, not refused)",
    )
    e.add_argument(
        "--video", help="render the first two episodes to this .mp4 (H.264) or .gif file"
    )
    e.set_defaults(func=cmd_eval)

    x = sub.add_parser(
        "export",
        help=help_for("export"),
        description="Write a run's deterministic actor as ONNX (observation in, action in "
        "[-1, 1] out) with a JSON sidecar: task, layouts and units, rate, provenance.",
    )
    x.add_argument("source", help="run folder or checkpoint folder")
    x.add_argument("--format", default="onnx", choices=("onnx",), help="file format")
    x.add_argument("--out", required=True, help="POLICY.onnx (the sidecar: POLICY.json)")
    x.set_defaults(func=cmd_export)

    c = sub.add_parser(
        "curve",
        help=help_for("curve"),
        description="Success, return and cost per periodic evaluation of a run folder (from "
        "results.json, or from the newest checkpoint while it trains).",
    )
    c.add_argument("run_dir", help="run folder")
    c.add_argument("--format", choices=("table", "csv"), default="table", help="output format")
    c.set_defaults(func=cmd_curve)
