"""The plain progress lines that ``sdrl-bench run`` writes when its output is not a terminal."""

from __future__ import annotations

import io

import numpy as np
from rich.console import Console

from sdrl_bench.cli.run import LineReporter
from sdrl_bench.config.cost_names import COST_NAMES


def _stats(evaluations: int, success: float | None = None) -> dict:
    return {
        "steps_per_s": 10.0,
        "episode_cost": 1.5,
        "lambda": None,
        "evaluations": evaluations,
        "eval_success_rate": success,
    }


def test_one_line_per_interval_and_one_per_evaluation():
    out = io.StringIO()
    reporter = LineReporter(Console(file=out, width=200), total=1000, label="tqc", every_s=3600)
    reporter(100, _stats(0))  # first report: printed
    reporter(200, _stats(0))  # within the interval, no evaluation: not printed
    reporter(500, _stats(1, success=0.0))  # an evaluation: printed
    reporter(600, _stats(1, success=0.0))
    reporter(1000, _stats(2, success=0.0))  # another, with the same success rate: printed
    lines = out.getvalue().splitlines()
    assert [line.split(" env steps")[0] for line in lines] == [
        "tqc: 100/1000",
        "tqc: 500/1000",
        "tqc: 1000/1000",
    ]
    assert "ETA ~50 s" in lines[1]  # 500 steps left at 10 steps/s
    assert "eval success 0.00" in lines[1] and "ep cost 1.50" in lines[0]


def test_progress_lines_show_the_nonzero_multipliers():
    from sdrl_bench.config.cost_names import COST_NAMES

    out = io.StringIO()
    reporter = LineReporter(Console(file=out, width=200), total=1000, label="lag", every_s=0)
    lam = [0.0] * len(COST_NAMES)
    lam[COST_NAMES.index("collision_velocity")] = 0.62
    reporter(100, {**_stats(0), "lambda": lam})
    reporter(200, {**_stats(1), "lambda": [0.0] * len(COST_NAMES)})
    first, second = out.getvalue().splitlines()
    assert first.endswith("λ: collision_velocity=0.62")
    assert second.endswith("λ: all 0")


def test_progress_lines_keep_their_interval_when_steps_are_slow(monkeypatch):
    """30 s per env step (an overloaded machine, the authors' learner): the callback still
    reports every step and the log gets a line each minute, not every 200 steps."""
    from sdrl_bench.algos import callbacks as callbacks_module
    from sdrl_bench.algos.callbacks import ConstraintCallback
    from sdrl_bench.cli import run as run_module

    clock = [1000.0]
    monkeypatch.setattr(callbacks_module.time, "monotonic", lambda: clock[0])
    monkeypatch.setattr(run_module.time, "monotonic", lambda: clock[0])
    out = io.StringIO()
    reporter = LineReporter(Console(file=out, width=200), total=100, label="slow", every_s=60)
    callback = ConstraintCallback(None, window=10, reporter=reporter)
    cost = np.zeros(len(COST_NAMES))
    for step in range(1, 11):
        clock[0] += 30.0
        callback.num_timesteps = step
        callback.locals = {"infos": [{"cost": cost}], "rewards": [0.0], "dones": [False]}
        callback._on_step()
    lines = out.getvalue().splitlines()
    assert [line.split(" env steps")[0] for line in lines] == [
        "slow: 1/100",
        "slow: 3/100",
        "slow: 5/100",
        "slow: 7/100",
        "slow: 9/100",
    ]
    assert "30.0 s/step" in lines[-1]
    assert "ETA ~46 min" in lines[-1]  # 91 steps left at 1/30 steps/s, measured over 60 s


def test_no_eta_from_the_warm_up_speed():
    out = io.StringIO()
    reporter = LineReporter(Console(file=out, width=200), total=1000, label="w", every_s=0)
    reporter(1, {**_stats(0), "steps_per_s": 600.0, "rate_span_s": 0.5})
    reporter(500, {**_stats(1), "rate_span_s": 40.0})
    first, second = out.getvalue().splitlines()
    assert "ETA after warm-up" in first and "ETA ~50 s" in second


def test_no_speed_is_shown_before_it_is_measured():
    """The first report of a run comes a step after the start: its "steps/s" (hundreds, from
    the warm-up's uniform actions) said nothing about the run's speed."""
    out = io.StringIO()
    reporter = LineReporter(Console(file=out, width=200), total=1000, label="w", every_s=0)
    reporter(1, {**_stats(0), "steps_per_s": 600.0, "rate_span_s": 0.5})
    reporter(2, {**_stats(1), "steps_per_s": 0.0, "rate_span_s": 0.0})
    reporter(300, {**_stats(2), "steps_per_s": 40.0, "rate_span_s": 12.0})
    first, second, third = out.getvalue().splitlines()
    assert "measuring speed" in first and "600" not in first
    assert "measuring speed" in second
    assert "40.0 steps/s" in third and "ETA ~18 s" in third


def test_the_callbacks_speed_is_the_last_windows_only(monkeypatch):
    from sdrl_bench.algos import callbacks as callbacks_module
    from sdrl_bench.algos.callbacks import ConstraintCallback

    clock = [0.0]
    monkeypatch.setattr(callbacks_module.time, "monotonic", lambda: clock[0])
    callback = ConstraintCallback(None, window=10, rate_window_s=60.0)
    callback.num_timesteps = 0
    assert callback.stats()["steps_per_s"] == 0.0  # one sample: not measured yet
    for step in range(1, 200):  # 100 steps/s for 1 s, then 1 step/s
        clock[0] += 0.01 if step <= 100 else 1.0
        callback.num_timesteps = step
        rate = callback.stats()["steps_per_s"]
    assert rate < 1.5  # the fast start has left the 60 s window


def test_the_live_bar_keeps_its_eta_and_speed_whole_in_80_columns():
    from sdrl_bench.cli.run import ProgressReporter

    out = io.StringIO()
    console = Console(file=out, width=80, force_terminal=True, color_system=None)
    with ProgressReporter(console, total=100_000, label="tqc on grasp (seed 0)") as reporter:
        reporter(40_000, {**_stats(8, success=0.5), "rate_span_s": 60.0})
        reporter.progress.refresh()
    text = out.getvalue()
    assert "ETA ~1.7 h" in text  # 60k steps left at 10 steps/s
    assert "10.0 steps/s" in text and "…" not in text
