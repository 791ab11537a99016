"""Statistics across seeds, after rliable (Agarwal et al. 2021), in plain numpy.

* ``iqm``: interquartile mean (mean of the middle 50 %, with fractional end weights, as
  ``scipy.stats.trim_mean(x, 0.25)`` for sizes divisible by 4).
* ``stratified_bootstrap_ci``: percentile CI of a statistic over runs, resampling runs with
  replacement *within each task* (stratum) and pooling, as rliable does.
* ``probability_of_improvement``: P(X > Y) + 0.5 P(X = Y) between the runs of two algorithms,
  averaged over tasks, with a stratified bootstrap CI.
* ``ratio_ci``: percentile CI of stat(X) / stat(Y) (the mean, or the IQM) between two
  algorithms' runs on one task, each side's runs resampled with replacement on its own (one
  task: the stratified bootstrap's only stratum); ``ratio_of_means_ci`` is it for the mean.

We implement the method instead of depending on ``rliable``: its package pulls in plotting
stacks (seaborn, arch) for ~60 lines of numpy, and the tests pin our numbers against hand
computations and SciPy's ``trim_mean``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

Statistic = Callable[[np.ndarray], float]


def iqm(values: Sequence[float] | np.ndarray) -> float:
    x = np.sort(np.asarray(values, dtype=np.float64))
    n = len(x)
    if n == 0:
        raise ValueError("iqm of no values")
    lo, hi = 0.25 * n, 0.75 * n
    weights = np.clip(np.minimum(np.arange(1, n + 1), hi) - np.maximum(np.arange(n), lo), 0, 1)
    return float((weights * x).sum() / weights.sum())


def mean(values: Sequence[float] | np.ndarray) -> float:
    return float(np.mean(values))


def stratified_bootstrap_ci(
    scores: Mapping[str, Sequence[float]],
    statistic: Statistic = mean,
    reps: int = 2000,
    confidence: float = 0.95,
    seed: int = 0,
) -> tuple[float, float, float]:
    """(point estimate, low, high) of ``statistic`` over the pooled runs of every task."""
    strata = [np.asarray(v, dtype=np.float64) for v in scores.values()]
    if not strata or any(len(s) == 0 for s in strata):
        raise ValueError("every task needs at least one run")
    point = statistic(np.concatenate(strata))
    rng = np.random.default_rng(seed)
    samples = np.empty(reps)
    for i in range(reps):
        pooled = [s[rng.integers(0, len(s), len(s))] for s in strata]
        samples[i] = statistic(np.concatenate(pooled))
    alpha = (1.0 - confidence) / 2
    low, high = np.quantile(samples, [alpha, 1.0 - alpha])
    return point, float(low), float(high)


def _prob_greater(x: np.ndarray, y: np.ndarray) -> float:
    greater = (x[:, None] > y[None, :]).mean()
    ties = (x[:, None] == y[None, :]).mean()
    return float(greater + 0.5 * ties)


def probability_of_improvement(
    x: Mapping[str, Sequence[float]],
    y: Mapping[str, Sequence[float]],
    reps: int = 2000,
    confidence: float = 0.95,
    seed: int = 0,
) -> tuple[float, float, float]:
    """P(algorithm X scores higher than Y on a random run of a random shared task), with CI."""
    tasks = sorted(set(x) & set(y))
    if not tasks:
        raise ValueError("the two algorithms share no task")
    xs = [np.asarray(x[t], dtype=np.float64) for t in tasks]
    ys = [np.asarray(y[t], dtype=np.float64) for t in tasks]
    point = float(np.mean([_prob_greater(a, b) for a, b in zip(xs, ys, strict=True)]))
    rng = np.random.default_rng(seed)
    samples = np.empty(reps)
    for i in range(reps):
        samples[i] = np.mean(
            [
                _prob_greater(
                    a[rng.integers(0, len(a), len(a))], b[rng.integers(0, len(b), len(b))]
                )
                for a, b in zip(xs, ys, strict=True)
            ]
        )
    alpha = (1.0 - confidence) / 2
    low, high = np.quantile(samples, [alpha, 1.0 - alpha])
    return point, float(low), float(high)


def ratio_ci(
    x: Sequence[float],
    y: Sequence[float],
    statistic: Statistic = mean,
    reps: int = 2000,
    confidence: float = 0.95,
    seed: int = 0,
) -> tuple[float, float]:
    """(low, high) of statistic(x) / statistic(y) over bootstrap resamples of each side's runs;
    the edge cases are ``ratio_of_means_ci``'s."""
    a, b = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    if len(a) == 0 or len(b) == 0:
        raise ValueError("both sides need at least one run")
    rng = np.random.default_rng(seed)
    rows_a = a[rng.integers(0, len(a), (reps, len(a)))]
    rows_b = b[rng.integers(0, len(b), (reps, len(b)))]
    if statistic is mean:  # the mean of every resample at once
        num, den = rows_a.mean(axis=1), rows_b.mean(axis=1)
    else:
        num = np.array([statistic(row) for row in rows_a])
        den = np.array([statistic(row) for row in rows_b])
    with np.errstate(divide="ignore", invalid="ignore"):
        ratios = num / den
    ratios = ratios[~np.isnan(ratios)]
    if len(ratios) == 0:
        raise ValueError("every resample is 0 / 0")
    alpha = (1.0 - confidence) / 2
    low, high = np.quantile(ratios, [alpha, 1.0 - alpha], method="inverted_cdf")
    return float(low), float(high)


def ratio_of_means_ci(
    x: Sequence[float],
    y: Sequence[float],
    reps: int = 2000,
    confidence: float = 0.95,
    seed: int = 0,
) -> tuple[float, float]:
    """(low, high) of mean(x) / mean(y) over bootstrap resamples of the runs of each side.

    A resample whose denominator is 0 gives inf (nan when the numerator is 0 too; those are
    left out), and the quantiles are taken without interpolation ("inverted_cdf"), so an end
    of the interval may be inf but never a blend of inf and a number. With three runs a side
    there are only 10 distinct resamples of each: the interval says how far the seeds spread,
    not more."""
    return ratio_ci(x, y, mean, reps, confidence, seed)
