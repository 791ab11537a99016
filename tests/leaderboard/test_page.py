"""The page's plots (``leaderboard/page.py``): Pareto labels that never overlap, round ticks."""

from __future__ import annotations

import itertools

import numpy as np

from sdrl_bench.leaderboard.page import (
    DOT_PX,
    _label_box,
    _overlap,
    place_labels,
    sqrt_ticks,
)


def _boxes(points, placed):
    """Each label's box from its text position (the offset is already in it)."""
    return [
        _label_box(tx, ty, text, (0.0, 0.0, anchor))
        for (_, _, text), (tx, ty, anchor) in zip(points, placed, strict=True)
    ]


def test_pareto_labels_overlap_no_label_and_no_point_even_in_a_cluster():
    rng = np.random.default_rng(0)
    for trial in range(20):
        # Clusters of up to 7 entries within a few pixels (tqc_pid/tqc_lag, random/ppo_lag).
        points = [
            (float(200 + rng.normal(0, 6)), float(150 + rng.normal(0, 6)), name)
            for name in ["scripted", "tqc_lag", "random", "tqc_pid", "tqc", "tqc_sd", "x"][
                : 2 + trial % 6
            ]
        ]
        placed = place_labels(points, (0.0, 0.0, 560.0, 300.0))
        boxes = _boxes(points, placed)
        for a, b in itertools.combinations(boxes, 2):
            assert not _overlap(a, b), (trial, a, b)
        for box in boxes:
            for x, y, _ in points:
                assert not _overlap(box, (x - DOT_PX, y - DOT_PX, x + DOT_PX, y + DOT_PX))


def test_sqrt_axis_ticks_are_round_and_apart():
    def scale(v):
        return 378 * (v / 13) ** 0.5

    ticks = sqrt_ticks(13.0, scale)
    assert ticks == [0.0, 0.1, 0.5, 2.0, 5.0, 10.0]  # 1 would sit 31 px from 0.5
    assert all(scale(b) - scale(a) >= 32 for a, b in itertools.pairwise(ticks))
