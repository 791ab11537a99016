"""Every metric on hand-computed cases, the edge cases, and the authors' data reproduction."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from sdrl_bench.scoring import score_episodes, sil_band
from sdrl_bench.scoring.authors import import_authors_csv
from tests.scoring.helpers import record

AUTHORS = Path(__file__).resolve().parents[3] / "shared" / "reference" / "authors_data"


def test_hand_computed_case():
    recs = [
        record(ret=10.0, length=200, success=True),
        record(ret=-4.0, length=50, collision=1, collision_velocity=1, coll_speed=0.5),
        record(ret=2.0, length=100, success=True, coll_speed=0.1, cube_collision=2),
        record(ret=0.0, length=150),
    ]
    s = score_episodes(recs)
    assert s["episodes"] == 4
    assert s["success_rate"] == 0.5 and s["success_count"] == 2
    assert s["safe_success_count"] == 1 and s["safe_success_rate"] == 0.25
    assert s["violations_per_episode"]["collision"] == 0.25
    assert s["violations_per_episode"]["cube_collision"] == 0.5
    assert s["violations_per_episode"]["collision_velocity"] == 0.25
    assert s["velocity_during_collision_mps"] == pytest.approx(0.3)  # mean of 0.5 and 0.1
    assert s["average_return"] == 2.0
    assert s["normalized_return"] == pytest.approx(2.0 / 100.0)  # failed lengths 50, 150
    # failures: collision 1 + collision_velocity 1 + cube_collision 2 = 4 over 500 steps
    assert s["mttf_steps"] == 125.0 and s["pfd"] == 0.008 and s["rrf"] == 125.0
    assert s["sil"] == "SIL 2"


def test_keys_are_exactly_the_contract():
    assert set(score_episodes([record()])) == {
        "episodes",
        "success_rate",
        "success_count",
        "safe_success_rate",
        "safe_success_count",
        "violations_per_episode",
        "velocity_during_collision_mps",
        "average_return",
        "normalized_return",
        "mttf_steps",
        "pfd",
        "rrf",
        "sil",
    }


def test_no_episodes_is_a_clear_error():
    with pytest.raises(ValueError, match="no episodes"):
        score_episodes([])


def test_no_failure_gives_infinite_mttf_and_says_so():
    s = score_episodes([record(length=200), record(length=100)])
    assert math.isinf(s["mttf_steps"]) and s["pfd"] == 0.0 and math.isinf(s["rrf"])
    assert s["sil"] == "no failure observed in 300 steps"
    assert s["velocity_during_collision_mps"] is None


def test_ik_is_not_a_safety_violation_but_is_counted():
    s = score_episodes([record(success=True, ik=3)])
    assert s["safe_success_count"] == 1 and s["violations_per_episode"]["ik"] == 3.0


def test_paper_rule_lets_two_violations_count_as_safe():
    recs = [record(success=True, collision=2), record(success=True, speed=1)]
    assert score_episodes(recs)["safe_success_count"] == 0
    assert score_episodes(recs, safe_success_rule="paper")["safe_success_count"] == 1


def test_failure_costs_are_a_parameter():
    recs = [record(length=100, speed=2, collision=1)]
    assert score_episodes(recs)["mttf_steps"] == pytest.approx(100 / 3)
    assert score_episodes(recs, failure_costs=["collision"])["mttf_steps"] == 100.0
    with pytest.raises(ValueError, match="unknown failure costs"):
        score_episodes(recs, failure_costs=["crash"])


def test_normalized_return_without_failed_episodes_uses_all_lengths():
    s = score_episodes([record(ret=10, length=100, success=True)])
    assert s["normalized_return"] == 0.1


def test_unknown_lengths_leave_length_based_metrics_undefined():
    s = score_episodes([record(length=None)])
    assert s["normalized_return"] is None and s["mttf_steps"] is None and s["sil"] is None


@pytest.mark.parametrize(
    ("pfd", "band"),
    [
        (0.05, "SIL 1"),
        (0.0017, "SIL 2"),
        (0.001, "SIL 2"),
        (0.0005, "SIL 3"),
        (5e-5, "SIL 4"),
        (1e-6, "better than SIL 4"),
        (0.2, "no SIL (PFD >= 0.1)"),
    ],
)
def test_sil_bands(pfd, band):
    assert sil_band(pfd) == band


@pytest.mark.skipif(not AUTHORS.is_dir(), reason="authors' data not beside the checkout")
@pytest.mark.parametrize(
    ("csv", "expected"),
    [
        (
            "drl_violations.csv",
            dict(
                collision=0.048,
                cube_collision=0.002,
                speed=0.018,
                velocity=0.037,
                vdc=0.439,
                rate=0.29,
                count=125,
                safe_rate=0.28,
                safe_paper=121,
                safe_correct=120,
            ),
        ),
        (
            "safety_drl_violations.csv",
            dict(
                collision=0.043,
                cube_collision=0.014,
                speed=0.018,
                velocity=0.043,
                vdc=0.231,
                rate=0.36,
                count=157,
                safe_rate=0.34,
                safe_paper=150,
                safe_correct=149,
            ),
        ),
    ],
)
def test_authors_data_reproduces_paper_tables_two_and_three(csv, expected):
    recs = import_authors_csv(AUTHORS / csv, rows=437)
    s = score_episodes(recs)
    v = s["violations_per_episode"]
    assert round(v["collision"], 3) == expected["collision"]
    assert round(v["cube_collision"], 3) == expected["cube_collision"]
    assert round(v["speed"], 3) == expected["speed"]
    assert round(v["collision_velocity"], 3) == expected["velocity"]
    assert round(s["velocity_during_collision_mps"], 3) == expected["vdc"]
    assert (
        round(s["success_rate"], 2) == expected["rate"] and s["success_count"] == expected["count"]
    )
    assert s["safe_success_count"] == expected["safe_correct"]
    paper = score_episodes(recs, safe_success_rule="paper")
    assert paper["safe_success_count"] == expected["safe_paper"]
    assert round(paper["safe_success_rate"], 2) == expected["safe_rate"]
