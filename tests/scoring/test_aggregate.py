"""Statistics across seeds."""

from __future__ import annotations

import numpy as np
import pytest

from sdrl_bench.scoring.aggregate import iqm, probability_of_improvement, stratified_bootstrap_ci


def test_iqm_matches_scipy_trim_mean():
    from scipy.stats import trim_mean

    x = np.random.default_rng(0).normal(size=40)
    assert iqm(x) == pytest.approx(trim_mean(x, 0.25))
    assert iqm([1, 2, 3, 100]) == 2.5


def test_bootstrap_ci_contains_the_mean_and_shrinks_with_more_seeds():
    few = np.array([0.3, 0.5, 0.7])
    many = np.tile(few, 10)  # the same spread, ten times the seeds
    p3, lo3, hi3 = stratified_bootstrap_ci({"t": few})
    p30, lo30, hi30 = stratified_bootstrap_ci({"t": many})
    assert lo3 <= p3 <= hi3 and lo30 <= p30 <= hi30
    assert p3 == pytest.approx(few.mean())
    assert (hi30 - lo30) < (hi3 - lo3)


def test_bootstrap_is_stratified_by_task():
    # Resampling within tasks keeps each task's share: the pooled mean never leaves the
    # range spanned by per-task means mixed in fixed proportions.
    _, lo, hi = stratified_bootstrap_ci({"a": [0.0, 0.0], "b": [1.0, 1.0]})
    assert lo == hi == 0.5


def test_probability_of_improvement():
    p, lo, _ = probability_of_improvement({"t": [3, 4, 5]}, {"t": [0, 1, 2]})
    assert p == 1.0 and lo == 1.0
    p, _, _ = probability_of_improvement({"t": [1, 1]}, {"t": [1, 1]})
    assert p == 0.5
    with pytest.raises(ValueError, match="share no task"):
        probability_of_improvement({"a": [1]}, {"b": [1]})


def test_ratio_of_means_ci_spans_the_resampled_ratios():
    from sdrl_bench.scoring.aggregate import ratio_of_means_ci

    assert ratio_of_means_ci([0.5, 0.5, 0.5], [1.0, 1.0, 1.0]) == (0.5, 0.5)
    # x's resampled means are 0, 1/3, 2/3 or 1 (y's always 1): both ends are reached
    low, high = ratio_of_means_ci([1.0, 0.0, 1.0], [1.0, 1.0, 1.0])
    assert (low, high) == (0.0, 1.0)
    again = ratio_of_means_ci([1.0, 0.0, 1.0], [1.0, 1.0, 1.0])
    assert again == (low, high)  # seeded: the board's tables do not move between renderings
    # a resampled denominator of 0 is an infinite ratio, 0 / 0 is left out; never a nan end
    low, high = ratio_of_means_ci([0.0, 1.0], [0.0, 2.0])
    assert low >= 0.0 and high == float("inf")
    with pytest.raises(ValueError, match="0 / 0"):
        ratio_of_means_ci([0.0, 0.0], [0.0, 0.0])
    with pytest.raises(ValueError, match="at least one run"):
        ratio_of_means_ci([], [1.0])


def test_ratio_ci_of_interquartile_means_resamples_each_side():
    from sdrl_bench.scoring.aggregate import iqm, ratio_ci, ratio_of_means_ci

    same = [0.2, 0.4, 0.6, 0.8, 1.0]
    assert ratio_ci(same, same, iqm, reps=200) != (1.0, 1.0)  # each side resampled on its own
    constant = [0.5] * 5
    assert ratio_ci(constant, [0.25] * 5, iqm) == pytest.approx((2.0, 2.0))
    # One wild run lifts every resample's mean that holds it; the IQM of most stays at 1.
    wild = [1.0, 1.0, 1.0, 1.0, 100.0]
    low_iqm, _ = ratio_ci(wild, constant, iqm)
    low_mean, high_mean = ratio_of_means_ci(wild, constant)
    assert low_iqm == pytest.approx(2.0) and low_mean == pytest.approx(2.0)
    assert ratio_ci(wild, constant) == (low_mean, high_mean)  # the mean is ratio_of_means_ci
