"""The paper's claim on the board (``leaderboard/claim.py``): ratios against tqc, the 0.5 / 0.8
thresholds, provisional below three seeds, missing baselines, whether a verdict lies beyond the
seeds' spread, and its place on both pages."""

from __future__ import annotations

import pytest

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
    return claim.claim_checks({(table, "grasp"): list(rows)})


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
    assert [by_algo[a].verdict() for a in claim.CHALLENGERS] == ["yes", "no", "no"]


def test_fewer_than_three_seeds_is_provisional_and_a_missing_baseline_is_not_run():
    checks = _checks(_row("tqc", 0.8, 4.0, seeds=3), _row("tqc_sd", 0.9, 0.5, seeds=1))
    by_algo = {c.algo: c for c in checks["grasp"]}
    assert by_algo["tqc_sd"].verdict() == "yes (provisional: 1 and 3 of 3 seeds)"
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


def test_intervals_say_whether_a_verdict_is_beyond_the_seeds_spread():
    checks = _checks(
        _seeds_row("tqc", [1.0, 1.0, 1.0], [4.0, 4.0, 4.0]),
        _seeds_row("tqc_sd", [0.9, 0.9, 0.9], [1.0, 1.0, 1.0]),  # firmly holds
        _seeds_row("tqc_lag", [1.0, 0.0, 1.0], [0.0, 0.0, 0.0]),  # "no" on 0.67 of tqc's success
        _seeds_row("tqc_pid", [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),  # firmly fails
    )["grasp"]
    sd, lag, pid = checks
    assert sd.success_interval == pytest.approx((0.9, 0.9))
    assert sd.violation_interval == pytest.approx((0.25, 0.25))
    assert (sd.verdict(), sd.beyond_noise()) == ("yes", "yes")
    # its resampled success runs from 0 to 1 of tqc's: the "no" is within the seeds' spread
    assert lag.success_interval == (0.0, 1.0)
    assert (lag.verdict(), lag.beyond_noise()) == ("no", "no: within the seeds' spread")
    assert (pid.verdict(), pid.beyond_noise()) == ("no", "yes")
    assert lag.cells()[3] == "0.67 [0.00, 1.00]"
    assert lag.cells()[-1] == "no: within the seeds' spread"


def test_one_seed_on_a_side_gives_no_interval():
    checks = _checks(
        _seeds_row("tqc", [1.0, 1.0, 1.0], [4.0, 4.0, 4.0]),
        _seeds_row("tqc_sd", [0.9], [1.0]),
    )["grasp"]
    assert checks[0].success_interval is None and checks[0].beyond_noise() == "-"
    assert checks[0].cells()[3] == "0.90"
