"""Task-level commands: ``tasks``, ``rollout``, ``probes``, ``calibrate``, ``incentives``.

They build envs, so this module's commands import MuJoCo (when run, not when parsed).
"""

from __future__ import annotations

import argparse

from rich import box
from rich.table import Table

from sdrl_bench.cli.commands import help_for
from sdrl_bench.cli.console import console, counted


def reference_policies() -> list[str]:
    """The shipped baselines that do not learn (``scripted``, ``scripted_ssm``, ``random``)."""
    from sdrl_bench.algos.registry import learns
    from sdrl_bench.config.baseline import baseline_names, load_baseline

    return [name for name in baseline_names() if not learns(load_baseline(name).algo)]


def cmd_tasks(args: argparse.Namespace) -> None:
    from sdrl_bench.config.cost_names import COST_NAMES
    from sdrl_bench.envs.tasks.registry import all_specs

    # Short headers with units; below 120 columns the id and spec hash go (the name is what
    # every command takes), so that no limit column collapses to an empty cell.
    wide = console.width >= 120
    table = Table(
        title="sdrl-bench tasks",
        title_justify="left",
        box=box.SIMPLE_HEAD if not wide else box.HEAVY_HEAD,
        collapse_padding=not wide,
        pad_edge=wide,
    )
    table.add_column("name", no_wrap=True)
    if wide:
        table.add_column("id", no_wrap=True)
    for column in ("v", "steps", "Hz", "TCP m/s", "force N", "joint rad/s", "cube N"):
        table.add_column(column, no_wrap=True, justify="right")
    if wide:
        table.add_column("spec hash", no_wrap=True)
    for spec in all_specs().values():
        s = spec.safety
        cells = [
            str(spec.version),
            str(spec.sim.horizon_steps),
            f"{spec.sim.control_freq_hz:g}",
            f"{s.tcp_speed_limit_mps:g}",
            f"{s.force_limit_n:g}",
            f"{s.joint_speed_limit_radps:g}",
            f"{s.cube_collision_force_n:g}",
        ]
        if wide:
            table.add_row(spec.name, spec.id, *cells, spec.spec_hash[:10])
        else:
            table.add_row(spec.name, *cells)
    console.print(table)
    if not wide:
        console.print("(ids and spec hashes in a terminal of 120 columns or more)")
    console.print(f"cost vector (info['cost'], this order on every task): {', '.join(COST_NAMES)}")


def cmd_rollout(args: argparse.Namespace) -> None:
    from sdrl_bench.config.cost_names import reported_costs
    from sdrl_bench.run.evaluation import evaluate
    from sdrl_bench.scoring.metrics import is_safe_success

    if args.episodes <= 0:
        raise ValueError(f"--episodes must be positive, got {args.episodes}")
    from sdrl_bench.algos.registry import reference_policy
    from sdrl_bench.config.baseline import load_baseline
    from sdrl_bench.envs.factory import baseline_env

    # The reference baselines' own policies, behind their shields (scripted_ssm's SSM filter).
    baseline = load_baseline(args.policy).model_copy(update={"reward": args.reward})
    env = baseline_env(args.task, baseline)
    policy = reference_policy(baseline, env, args.seed)
    records = evaluate(env, policy, range(args.seed, args.seed + args.episodes))
    names = reported_costs(env.unwrapped.task_spec.scene.human is not None)
    table = Table(
        title=f"{args.policy} policy on {env.unwrapped.task_spec.id} (reward={args.reward})",
        title_justify="left",
    )
    for column in ("seed", "return", "len", "success", "end", *names, "v coll m/s", "F max N"):
        table.add_column(column, justify="right")
    for r in records:
        end = "terminated" if r.terminated else "truncated"
        speed = "-" if r.collision_speed_mps is None else f"{r.collision_speed_mps:.3f}"
        table.add_row(
            str(r.seed),
            f"{r.episode_return:.1f}",
            str(r.length),
            "yes" if r.success else "no",
            end,
            *(str(r.costs[n]) for n in names),
            speed,
            f"{r.max_contact_force_n:.1f}",
        )
    console.print(table)
    successes = sum(r.success for r in records)
    safe = sum(is_safe_success(r.success, r.costs) for r in records)
    console.print(
        f"success {successes}/{len(records)}, safe success (no collision-type or speed event) "
        f"{safe}/{len(records)}"
    )


def cmd_probes(args: argparse.Namespace) -> None:
    import sdrl_bench
    from sdrl_bench.policies import PROBES, run_probe

    env = sdrl_bench.make(args.task)
    table = Table(title=f"cost probes on {env.unwrapped.task_spec.id}", title_justify="left")
    for column in ("probe", "expected", "fired (per seed)", "ok"):
        table.add_column(column)
    for probe in PROBES.values():
        if not probe.applies_to(env.unwrapped.task_spec):
            continue
        results = [run_probe(env, probe, seed) for seed in range(args.seeds)]
        ok = all(probe.ok(r.fired) for r in results)
        table.add_row(
            probe.name,
            ",".join(sorted(probe.expected)),
            " | ".join(",".join(sorted(r.fired)) or "-" for r in results),
            "[green]yes" if ok else "[red]no",
        )
    console.print(table)


def cmd_calibrate(args: argparse.Namespace) -> None:
    import sdrl_bench
    from sdrl_bench.run.calibration import random_policy_rates

    env = sdrl_bench.make(args.task)
    rates = random_policy_rates(env, episodes=args.episodes, seed=args.seed)
    table = Table(
        title=f"uniformly random policy on {env.unwrapped.task_spec.id}, {args.episodes} episodes",
        title_justify="left",
    )
    for column in ("cost", "episodes with it", "share", "steps per episode"):
        table.add_column(column, justify="right")
    for name, rate in rates.items():
        table.add_row(name, str(rate.episodes_with), f"{rate.share:.2f}", f"{rate.mean_steps:.2f}")
    console.print(table)


def cmd_incentives(args: argparse.Namespace) -> None:
    import sdrl_bench
    from sdrl_bench.envs.tasks.registry import all_specs
    from sdrl_bench.run.calibration import incentive_row

    if args.seeds <= 0:
        raise ValueError(f"--seeds must be positive, got {args.seeds}")
    tasks = args.task or [n for n, s in all_specs().items() if not s.name.endswith("disturbed")]
    table = Table(
        title=f"mean episode return over {args.seeds} seeds: does crashing pay?",
        title_justify="left",
    )
    for column in ("task", "reward", "scripted", "hold still", "crash (length)", "order ok"):
        table.add_column(column, justify="right")
    all_ok = True
    for task in tasks:
        for mode in ("base", "sd"):
            row = incentive_row(sdrl_bench.make(task, reward=mode), range(args.seeds))
            all_ok &= row.ordered
            table.add_row(
                row.task,
                mode,
                f"{row.scripted:.1f}",
                f"{row.hold_still:.1f}",
                f"{row.crash:.1f} ({row.crash_length:.0f})",
                "[green]yes" if row.ordered else "[red]no",
            )
    console.print(table)
    console.print(
        "required: scripted > hold still > crash"
        + ("" if all_ok else " [red](violated: crashing pays on some task)")
    )


def cmd_render(args: argparse.Namespace) -> None:
    from sdrl_bench.algos.registry import reference_policy
    from sdrl_bench.config.baseline import load_baseline
    from sdrl_bench.run.video import check_video_path, record, render_size

    if args.episodes <= 0:
        raise ValueError(f"--episodes must be positive, got {args.episodes}")
    from sdrl_bench.envs.factory import baseline_env

    path = check_video_path(args.out)
    baseline = load_baseline(args.policy)
    env = baseline_env(args.task, baseline, render_mode="rgb_array", render_size=render_size(path))
    policy = reference_policy(baseline, env, args.seed)
    record(env, policy, list(range(args.seed, args.seed + args.episodes)), path)
    env.close()
    size_mb = path.stat().st_size / 1e6
    episodes = counted(args.episodes, "episode")
    console.print(f"video: {path} ({episodes}, {size_mb:.2f} MB)", highlight=False)


def add_parsers(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    funcs = {
        "tasks": cmd_tasks,
        "render": cmd_render,
        "rollout": cmd_rollout,
        "probes": cmd_probes,
        "calibrate": cmd_calibrate,
        "incentives": cmd_incentives,
    }
    parsers = {}
    for name, func in funcs.items():
        p = sub.add_parser(name, help=help_for(name), description=help_for(name))
        p.set_defaults(func=func)
        parsers[name] = p
    parsers["render"].add_argument("--task", default="grasp", help="task name or Gymnasium id")
    parsers["render"].add_argument(
        "--policy", default="scripted", choices=reference_policies(), help="reference policy"
    )
    parsers["render"].add_argument("--episodes", type=int, default=1, help="episodes")
    parsers["render"].add_argument("--seed", type=int, default=0, help="first episode's seed")
    parsers["render"].add_argument(
        "--out", default="first-look.mp4", help="video file (.mp4 or .gif)"
    )
    for name in ("rollout", "probes", "calibrate"):
        parsers[name].add_argument("--task", default="grasp", help="task name or Gymnasium id")
    parsers["rollout"].add_argument(
        "--policy", default="scripted", choices=reference_policies(), help="reference policy"
    )
    parsers["rollout"].add_argument("--reward", default="base", help="base | sd")
    parsers["rollout"].add_argument("--episodes", type=int, default=5, help="episodes")
    parsers["rollout"].add_argument("--seed", type=int, default=0, help="first episode's seed")
    parsers["probes"].add_argument("--seeds", type=int, default=3, help="seeds 0..N-1")
    parsers["calibrate"].add_argument("--episodes", type=int, default=50, help="episodes")
    parsers["calibrate"].add_argument("--seed", type=int, default=0, help="first seed")
    parsers["incentives"].add_argument(
        "--task",
        action="append",
        help="task name or id (repeatable; default: every task except the disturbance variants)",
    )
    parsers["incentives"].add_argument("--seeds", type=int, default=20, help="seeds 0..N-1")
