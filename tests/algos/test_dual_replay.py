"""The open-loop multiplier replay (``algos/dual_replay.py``, ``sdrl-bench replay-multipliers``):
windows from a curve's cumulative training costs, the dual update in closed form, the
rollout-period update, and the bad inputs."""

from __future__ import annotations

import json

import numpy as np
import pytest

from sdrl_bench.algos.dual_replay import CostWindow, cost_windows, replay
from sdrl_bench.cli import main
from sdrl_bench.config.baseline import load_baseline
from sdrl_bench.config.cost_names import COST_NAMES
from sdrl_bench.config.loading import apply_overrides
from sdrl_bench.config.protocol import load_protocol
from tests.scoring.helpers import record, results


def _point(steps: int, **costs: int) -> dict:
    return {"env_steps": steps, "training_cost": {n: costs.get(n, 0) for n in COST_NAMES}}


def _rate(**rates: float) -> np.ndarray:
    out = np.zeros(len(COST_NAMES))
    for name, value in rates.items():
        out[COST_NAMES.index(name)] = value
    return out


def _lag(**multiplier: float):
    spec = {
        "multiplier.window_episodes": 1,
        **{f"multiplier.{k}": v for k, v in multiplier.items()},
    }
    return apply_overrides(load_baseline("tqc_lag"), spec, "baseline")


def test_windows_are_the_cost_rates_between_curve_points():
    curve = [
        _point(2000, collision_velocity=200, cube_collision=100),
        _point(1000, collision_velocity=50),
    ]
    windows = cost_windows(curve)
    assert [(w.start, w.end) for w in windows] == [(0, 1000), (1000, 2000)]
    np.testing.assert_allclose(windows[0].rate, _rate(collision_velocity=0.05))
    np.testing.assert_allclose(windows[1].rate, _rate(collision_velocity=0.15, cube_collision=0.1))


def test_a_curve_without_training_costs_is_refused():
    with pytest.raises(ValueError, match="no training cost"):
        cost_windows([{"env_steps": 1000}])


def test_dual_ascent_replay_is_the_closed_form_and_stops_at_the_cap():
    limits = dict(load_protocol("default").cost_limits)
    # 0.05 collision_velocity events per step, 200-step episodes: 10 per episode.
    windows = [CostWindow(0, 10_000, _rate(collision_velocity=0.05))]
    points = replay(windows, _lag(lr=0.01, max_value=50.0), limits, 200, "episode", 2000)
    assert [p.env_steps for p in points] == list(range(2000, 10_001, 2000))
    for p in points:  # one update per episode: lambda = episodes x lr x (10 - limit)
        expected = (p.env_steps // 200) * 0.01 * (10 - limits["collision_velocity"])
        assert p.multipliers["collision_velocity"] == pytest.approx(expected)
        assert p.multipliers["collision"] == 0.0  # below its limit: projected at 0
    capped = replay(windows, _lag(lr=0.01, max_value=2.0), limits, 200, "episode", 10_000)
    assert capped[-1].multipliers["collision_velocity"] == 2.0


def test_on_policy_learners_update_once_per_rollout():
    limits = dict(load_protocol("default").cost_limits)
    ppo = apply_overrides(load_baseline("ppo_lag"), {"multiplier.window_episodes": 1}, "baseline")
    n_steps = int(ppo.hyperparameters["n_steps"])
    horizon = n_steps // 8  # eight episodes per rollout
    windows = [CostWindow(0, 4 * n_steps, _rate(collision_velocity=0.05))]
    end = replay(windows, ppo, limits, horizon, "rollout", 4 * n_steps)[-1]
    per_episode = 0.05 * horizon
    expected = 4 * ppo.multiplier.lr * (per_episode - limits["collision_velocity"])
    assert end.multipliers["collision_velocity"] == pytest.approx(expected)


def test_a_baseline_without_multipliers_is_refused():
    with pytest.raises(ValueError, match="no multipliers"):
        replay([CostWindow(0, 100, _rate())], load_baseline("tqc"), {}, 200, "episode", 100)


def test_cli_prints_the_multipliers_and_names_a_file_without_costs(tmp_path, capsys):
    doc = results([record()], algo="tqc")
    evaluation = {"task": "grasp", "seeds": [0], "episodes": [record()]}
    doc["curve"] = [
        {**evaluation, **_point(5000, collision_velocity=250)},
        {**evaluation, **_point(10_000, collision_velocity=500)},
    ]
    path = tmp_path / "r.json"
    path.write_text(json.dumps(doc))
    argv = ["replay-multipliers", str(path), "--baseline", "tqc_lag", "--format", "csv"]
    assert main([*argv, "--set", "baseline.multiplier.lr=0.01"]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0] == "env steps,collision_velocity"
    assert out.splitlines()[-1].startswith('"10,000",')
    bare = tmp_path / "bare.json"
    bare.write_text(json.dumps(results([record()], algo="scripted")))
    assert main(["replay-multipliers", str(bare), "--baseline", "tqc_lag"]) != 0
    assert "bare.json" in capsys.readouterr().out
