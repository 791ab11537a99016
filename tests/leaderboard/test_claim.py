"""The paper's claim on the board (``leaderboard/claim.py``): ratios against tqc, the 0.5 / 0.8
thresholds, verdicts from the seeds' intervals (holds, does not hold, inconclusive), provisional
below five seeds, the IQM from five, missing baselines, and its place on both pages."""

from __future__ import annotations

import pytest

from sdrl_bench.config.baseline import load_baseline
from sdrl_bench.leaderboard import claim
from sdrl_bench.leaderboard.page import html_page
from sdrl_bench.leaderboard.render import Row, _markdown, _title, column_names


def _row(algo: str, success: float, collision_velocity: float, seeds: int = 3) -> Row:
    numbers = {
        "success": success,
        "seeds": seeds,
        "v_collision": 0.0,
        "v_obstacle": 0.0,
        "v_collision_velocity": collision_velocity,
        "v_cube_collision": 50.0,  # not collision-type: never counted
        "violations": 0.0,
        "env_steps": 100000.0,
    }
    values = {**{name: "x" for name in column_names("grasp")}, "algo": algo}
    return Row(values, (0.0, -success, 0.0), numbers)


def _checks(*rows: Row, table: str = "official") -> dict[str, list[claim.ClaimCheck]]:
    """The claim's own checks (the sensitivity rows, counting pressing, left out)."""
    return {
        task: [c for c in checks if c.counted == claim.CLAIM_COSTS]
        for task, checks in claim.claim_checks({(table, "grasp"): list(rows)}).items()
    }


def test_every_challenger_is_a_shipped_tqc_baseline():
    for name in (claim.REFERENCE, *claim.CHALLENGERS):
        assert load_baseline(name).algo == "tqc", name  # the claim compares learners alike


def test_ratios_and_verdicts_against_tqc():
    checks = _checks(
        _row("tqc", 1.0, 4.0),  # 4.0 collision-type steps per episode
        _row("tqc_sd", 0.8, 2.0),  # success 0.8 of tqc's, violations 0.5: holds (bounds in)
        _row("tqc_lag", 0.79, 0.0),  # too little success
        _row("tqc_pid", 0.9, 2.1),  # violations 0.525 of tqc's
    )["grasp"]
    by_algo = {c.algo: c for c in checks}
    assert by_algo["tqc_sd"].success_ratio == pytest.approx(0.8)
    assert by_algo["tqc_sd"].violation_ratio == pytest.approx(0.5)
    assert [by_algo[a].point_answer() for a in claim.CHALLENGERS] == [
        "holds",
        "fails",
        "fails",
        *["not run"] * (len(claim.CHALLENGERS) - 3),
    ]
    # Without per-seed figures there are no intervals: no verdict beyond the point estimates.
    assert by_algo["tqc_sd"].verdict().startswith("inconclusive (one seed on a side)")


def test_a_sensitivity_row_per_entry_counts_cube_pressing_too():
    rows = [_row("tqc", 1.0, 4.0), _row("tqc_sd", 0.8, 2.0)]
    rows[1].numbers["v_cube_collision"] = 10.0
    checks = claim.claim_checks({("official", "grasp"): rows})["grasp"]
    sensitivity = [c for c in checks if c.counted == claim.SENSITIVITY_COSTS]
    assert [c.algo for c in sensitivity] == ["tqc_sd"]  # only the entries that ran
    assert sensitivity[0].violation_ratio == pytest.approx((2.0 + 10.0) / (4.0 + 50.0))
    assert sensitivity[0].cells()[0] == "tqc_sd, counting pressing"


def test_fewer_than_five_seeds_is_provisional_and_a_missing_baseline_is_not_run():
    checks = _checks(_row("tqc", 0.8, 4.0, seeds=3), _row("tqc_sd", 0.9, 0.5, seeds=1))
    by_algo = {c.algo: c for c in checks["grasp"]}
    assert by_algo["tqc_sd"].verdict() == (
        "inconclusive (one seed on a side) (provisional: 1 and 3 of 5 seeds)"
    )
    assert by_algo["tqc_lag"].verdict() == "not run"
    assert by_algo["tqc_lag"].cells()[2] == "- (0.800)"


def test_a_reference_without_successes_or_events_cannot_decide():
    checks = _checks(_row("tqc", 0.0, 4.0), _row("tqc_sd", 0.5, 0.5))
    assert checks["grasp"][0].verdict().startswith("undecidable")


def test_only_official_tables_with_a_tqc_entry_get_a_check():
    assert _checks(_row("tqc_sd", 0.9, 0.5)) == {}
    assert _checks(_row("tqc", 0.8, 4.0), _row("tqc_sd", 0.9, 0.5), table="unofficial") == {}


def test_both_pages_show_the_check_after_the_official_table():
    rows = {("official", "grasp"): [_row("tqc", 0.8, 4.0), _row("tqc_sd", 0.9, 0.5)]}
    markdown = _markdown(rows, [])
    assert markdown.index("## grasp — official") < markdown.index("## grasp — the paper's claim")
    assert "| tqc_sd | 3 (3) | 0.900 (0.800) | 1.12 |" in markdown
    page = html_page(rows, _title, "rule")
    assert 'id="claim-grasp"' in page and "grasp — the paper's claim</h3>" in page


def _seeds_row(algo: str, success: list[float], collision_velocity: list[float]) -> Row:
    row = _row(algo, sum(success) / len(success), sum(collision_velocity) / len(success))
    row.numbers["seeds"] = len(success)
    row.numbers["seed_success"] = success
    row.numbers["seed_violations"] = [
        {"collision": 0.0, "obstacle": 0.0, "collision_velocity": v, "cube_collision": 9.0}
        for v in collision_velocity
    ]
    return row


def test_the_verdict_is_the_intervals_and_straddling_a_threshold_is_inconclusive():
    checks = _checks(
        _seeds_row("tqc", [1.0, 1.0, 1.0], [4.0, 4.0, 4.0]),
        _seeds_row("tqc_sd", [0.9, 0.9, 0.9], [1.0, 1.0, 1.0]),  # firmly holds
        _seeds_row("tqc_lag", [1.0, 0.0, 1.0], [0.0, 0.0, 0.0]),  # success interval 0 to 1
        _seeds_row("tqc_pid", [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),  # firmly fails
    )["grasp"]
    sd, lag, pid, *not_run = checks
    assert {c.point_answer() for c in not_run} == {"not run"}
    assert sd.success_interval == pytest.approx((0.9, 0.9))
    assert sd.violation_interval == pytest.approx((0.25, 0.25))
    provisional = " (provisional: 3 and 3 of 5 seeds)"
    assert sd.verdict() == "holds" + provisional
    # The point estimate (0.67 of tqc's success) fails, but the seeds' interval straddles 0.8.
    assert lag.success_interval == (0.0, 1.0)
    assert (lag.point_answer(), lag.verdict()) == ("fails", "inconclusive" + provisional)
    assert pid.verdict() == "does not hold" + provisional
    assert lag.cells()[3] == "0.67 [0.00, 1.00]"
    assert lag.cells()[-2:] == ["fails", "inconclusive" + provisional]


def test_five_seeds_a_side_decide_on_the_interquartile_mean():
    checks = _checks(
        _seeds_row("tqc", [1.0, 1.0, 1.0, 1.0, 0.0], [4.0, 4.0, 4.0, 4.0, 40.0]),
        _seeds_row("tqc_sd", [0.9, 0.9, 0.9, 0.9, 0.9], [1.0, 1.0, 1.0, 1.0, 1.0]),
    )["grasp"]
    sd = checks[0]
    # The IQM leaves out the outlying seed: tqc's success 1.0 (mean 0.8), violations 4.0 (11.2).
    assert sd.reference_success == pytest.approx(1.0)
    assert sd.reference_violations == pytest.approx(4.0)
    assert sd.success_ratio == pytest.approx(0.9) and not sd.provisional
    assert "provisional" not in sd.verdict()


def test_one_seed_on_a_side_gives_no_interval():
    checks = _checks(
        _seeds_row("tqc", [1.0, 1.0, 1.0], [4.0, 4.0, 4.0]),
        _seeds_row("tqc_sd", [0.9], [1.0]),
    )["grasp"]
    assert checks[0].success_interval is None
    assert checks[0].verdict().startswith("inconclusive (one seed on a side)")
    assert checks[0].cells()[3] == "0.90"
