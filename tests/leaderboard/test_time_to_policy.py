"""Time to a policy on the board (``leaderboard/time_to_policy.py``)."""

from __future__ import annotations

import pytest

from sdrl_bench.leaderboard import time_to_policy


def test_time_to_a_policy_takes_the_first_evaluation_at_the_threshold_and_median_over_seeds():
    def entry(successes: list[float], train_s: float = 600.0) -> tuple[str, str, dict]:
        curve = [
            {"env_steps": 5000 * (i + 1), "episodes": [{"success": s >= 0.5}, {"success": s >= 1}]}
            for i, s in enumerate(successes)
        ]
        run = {"task": "grasp", "algo": "tqc"}
        training = {"env_steps": 5000 * len(successes), "timings_s": {"train_s": train_s}}
        return ("official", "me", {"run": run, "curve": curve, "training": training})

    # Seed a: 0.5 at the 2nd evaluation (10k of 20k steps: half of 10 min); b: at the 3rd; c never.
    a, b, c = entry([0, 0.5, 1, 1]), entry([0, 0, 1, 1]), entry([0, 0, 0, 0])
    first = time_to_policy.entry_time(a[2])
    assert first.steps_to_threshold == 10000 and first.minutes_to_threshold == pytest.approx(5.0)
    assert first.auc == pytest.approx((0 + 0.5 + 1 + 1) / 4)
    (row,) = time_to_policy.rows([a, b, c], "grasp")
    assert row[:4] == ["tqc", "3", "2/3", "15.0k (10k, 15k, -)"]  # the never seed ranks last
    (row,) = time_to_policy.rows([a, c, c], "grasp")
    assert row[3].startswith("not reached")
    assert time_to_policy.rows([("unofficial", "me", a[2])], "grasp") == []
