"""``sdrl-bench plot`` writes readable PNG figures from results files."""

from __future__ import annotations

import json

from sdrl_bench.cli import main
from tests.scoring.helpers import record, results


def _doc(seed: int) -> dict:
    doc = results(
        [record(ret=1, success=True), record(collision=1, coll_speed=0.4, length=30)],
        algo="tqc",
        seed=seed,
    )
    doc["curve"] = [
        {
            "task": "grasp",
            "seeds": [0],
            "env_steps": step,
            "episodes": [record(ret=step / 100, success=step > 100 + seed * 50)],
        }
        for step in (100, 200, 300)
    ]
    doc["final_evaluation"]["collision_speed_profiles"] = [
        {"episode": 1, "before": 3, "speeds_mps": [0.5, 0.45, 0.4, 0.3]}
    ]
    return doc


def test_plot_writes_every_figure(tmp_path, capsys):
    paths = []
    for seed in range(3):
        path = tmp_path / f"r{seed}.json"
        path.write_text(json.dumps(_doc(seed)))
        paths.append(str(path))
    out = tmp_path / "figs"
    assert main(["plot", *paths, "--out", str(out)]) == 0
    names = {p.name for p in out.iterdir()}
    assert names == {
        "curve_success_rate.png",
        "curve_episode_cost.png",
        "curve_return.png",
        "curves_grasp.png",  # the per-task figure: success and cost per episode
        "violations.png",
        "collision_speed_profile.png",
    }
    for name in names:
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
