"""The plain progress lines that ``sdrl-bench run`` writes when its output is not a terminal."""

from __future__ import annotations

import io

from rich.console import Console

from sdrl_bench.cli.run import LineReporter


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
    assert "ETA 0.0 h" in lines[1]  # 500 steps left at 10 steps/s
    assert "eval success 0.00" in lines[1] and "ep cost 1.50" in lines[0]
