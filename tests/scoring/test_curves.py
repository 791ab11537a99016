"""Learning-curve bands across seeds (``sdrl_bench.scoring.curves``), the per-task figure of
``sdrl-bench plot --board`` and the leaderboard page's curves."""

from __future__ import annotations

import pytest

from sdrl_bench.cli import main
from sdrl_bench.leaderboard import submit
from sdrl_bench.leaderboard.curves_svg import curves_html
from sdrl_bench.leaderboard.render import current_official_files, render
from sdrl_bench.scoring.curves import curve_band
from tests.leaderboard.fixtures import official_doc, write
from tests.scoring.helpers import record


def _curve(successes_by_step: dict[int, list[bool]]) -> list[dict]:
    return [
        {"env_steps": step, "episodes": [record(success=s, collision=int(not s)) for s in done]}
        for step, done in successes_by_step.items()
    ]


def test_the_band_is_the_mean_over_seeds_with_a_bootstrap_interval_around_it():
    runs = [
        _curve({10: [False, False], 20: [True, True]}),
        _curve({10: [True, False], 20: [True, False]}),
        _curve({10: [False, False]}),  # still training: only its first evaluation
    ]
    band = curve_band(runs, "success_rate")
    assert band is not None and band.steps == [10, 20] and band.runs == 3
    assert band.mean == pytest.approx([0.5 / 3, 0.75])
    for low, mean, high in zip(band.low, band.mean, band.high, strict=True):
        assert 0.0 <= low <= mean <= high <= 1.0
    assert band.low[1] < band.high[1]  # seeds disagree at 20: a real interval
    cost = curve_band(runs, "episode_cost")
    assert cost is not None and cost.mean[1] == pytest.approx(0.25)
    assert curve_band(runs, "success_rate") == band  # seeded: the same band every time


def test_one_run_draws_its_own_line_and_no_run_draws_nothing():
    band = curve_band([_curve({5: [True, False]})], "success_rate")
    assert band is not None and band.mean == band.low == band.high == [0.5] and band.runs == 1
    assert curve_band([[], []], "success_rate") is None
    with pytest.raises(ValueError, match="valid: success_rate, episode_cost, return"):
        curve_band([], "successes")


def test_page_curves_have_a_panel_per_algorithm_and_a_band_only_across_seeds():
    text = curves_html(
        "grasp",
        {
            "tqc": [_curve({10: [True], 20: [True]}), _curve({10: [False], 20: [True]})],
            "tqc_sd": [_curve({10: [False], 20: [False]})],
            "scripted": [[]],
        },
    )
    assert text.count("<svg") == 4  # success and cost, a panel per algorithm
    assert text.count("<polyline") == 4  # two algorithms x two metrics; scripted has no curve
    assert text.count("<polygon") == 2  # a band for tqc (2 seeds) only
    assert "tqc (n=2)" in text and "tqc_sd (n=1)" in text and "scripted" not in text
    assert curves_html("grasp", {"scripted": [[]]}) == ""


def test_curve_axes_have_round_ticks():
    from sdrl_bench.leaderboard.curves_svg import nice_ticks

    assert nice_ticks(100_352) == [0, 25_000, 50_000, 75_000, 100_000]
    assert nice_ticks(152, 3) == [0, 50, 100, 150]
    assert nice_ticks(7.3, 3) == [0, 2.5, 5.0]
    text = curves_html("grasp", {"tqc": [_curve({5000: [True], 100_000: [False]})]})
    assert ">25k</text>" in text and ">100k</text>" in text


def test_the_board_page_and_plot_board_show_the_current_official_curves(tmp_path, capsys):
    board = tmp_path / "board"
    for seed in (0, 1):
        submit(write(tmp_path / f"s{seed}.json", official_doc(seed=seed)), board, "alice")
    assert len(current_official_files(board)) == 2
    page = render(board, "html")
    assert 'id="curves-grasp"' in page and "tqc (n=2)" in page
    out = tmp_path / "figs"
    assert main(["plot", "--board", str(board), "--out", str(out)]) == 0
    figure = (out / "curves_grasp.png").read_bytes()
    assert figure[:8] == b"\x89PNG\r\n\x1a\n" and len(figure) > 10_000
    assert [p.name for p in out.iterdir()] == ["curves_grasp.png"]
    with pytest.raises(SystemExit, match="not both"):
        main(["plot", str(tmp_path / "s0.json"), "--board", str(board), "--out", str(out)])
    with pytest.raises(SystemExit, match="no current official entries"):
        main(["plot", "--board", str(tmp_path / "empty"), "--out", str(out)])
