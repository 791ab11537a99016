"""Perturbations (checked, deterministic, real physics) and the robustness suite."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest

import sdrl_bench
from sdrl_bench.config.loading import SpecError
from sdrl_bench.config.perturbations import parse_perturbations, perturbation_overrides
from sdrl_bench.envs.tasks import all_specs
from sdrl_bench.run.robustness import HEADER, run_suite, suite_rows, table_rows
from sdrl_bench.run.runner import RunRequest, run

GRASP = all_specs()["grasp"]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("wind=2", "unknown perturbation 'wind'; valid: friction, cube_mass"),
        ("friction=abc", "not a number"),
        ("friction", "needs a value"),
        ("", "needs NAME=VALUE"),
    ],
)
def test_bad_perturbation_text_is_refused(text, message):
    with pytest.raises(SpecError, match=message):
        parse_perturbations(text)


@pytest.mark.parametrize(
    ("perturb", "field"),
    [
        ({"cube_mass": -1.0}, "cube_mass=-1"),
        ({"friction": 0.0}, "friction=0"),
        ({"latency": 200.0}, r"latency=200: must be a whole number in \[0, 199\]"),
        ({"latency": 1.5}, "latency=1.5"),
        ({"obs_noise": 0.1}, "obs_noise=0.1"),
    ],
)
def test_out_of_range_values_fail_before_any_episode(perturb, field):
    with pytest.raises(SpecError, match=field):
        perturbation_overrides(GRASP, perturb)


def test_perturbations_change_their_spec_fields_and_the_hash():
    overrides = perturbation_overrides(
        GRASP, {"friction": 2.0, "cube_mass": 3.0, "servo_gain": 0.7, "latency": 1}
    )
    env = sdrl_bench.make("grasp", overrides=overrides)
    spec = env.unwrapped.task_spec
    assert spec.scene.table_friction == pytest.approx((2.0, 0.01, 0.0002))
    assert spec.scene.cube_friction == pytest.approx((2.0, 0.01, 0.0002))
    assert spec.scene.cube_density_kg_m3 == pytest.approx(1500.0)
    assert spec.control.arm_kp[0] == pytest.approx(4200.0)
    assert spec.spec_hash != GRASP.spec_hash
    model = env.unwrapped.model
    cube = model.body_geomadr[env.unwrapped.sim.index.cube_body]
    assert model.geom_friction[cube][0] == pytest.approx(2.0)


def test_latency_executes_each_action_that_many_steps_late():
    env = sdrl_bench.make("grasp", overrides={"control.action_latency_steps": 2})
    obs, _ = env.reset(seed=0)
    tcp = [obs[:3].copy()]
    for _ in range(3):
        obs, *_ = env.step(np.array([1.0, 0.0, 0.0, -1.0]))
        tcp.append(obs[:3].copy())
    moved = [float(np.linalg.norm(b - a)) for a, b in itertools.pairwise(tcp)]
    assert moved[0] < 1e-3 and moved[1] < 1e-3 and moved[2] > 5e-3


def test_observation_noise_is_seeded_and_only_on_positions():
    def first_obs(noise, seed):
        env = sdrl_bench.make("grasp", overrides={"randomisation.position_noise_m": noise})
        return env.reset(seed=seed)[0]

    clean, noisy = first_obs(0.0, 3), first_obs(0.005, 3)
    assert np.array_equal(noisy, first_obs(0.005, 3))
    changed = np.flatnonzero(noisy != clean)
    assert set(changed) == set(range(0, 3)) | set(range(6, 12))  # tcp, cube, cube - tcp (m)


def test_the_standard_suite_runs_on_a_saved_policy(tmp_path):
    source = tmp_path / "scripted"
    run(
        RunRequest(
            algo="scripted",
            task="grasp",
            config="smoke",
            overrides={"protocol.final_eval_episodes": 1},
        ),
        source,
    )
    report = run_suite([source], episodes=1, out=tmp_path / "rob")
    rows = table_rows(report)
    assert [r[0] for r in rows][:2] == ["nominal", "friction x0.5"]
    assert len(rows) == len(suite_rows("standard")) == 11 and len(rows[0]) == len(HEADER)
    nominal = json.loads(report.files["nominal"][0].read_text())
    latency = json.loads(report.files["latency2"][0].read_text())
    assert latency["run"]["perturbation"] == {"latency": 2.0}
    assert "perturbation" not in nominal["run"]
    assert (
        latency["final_evaluation"]["task_spec_hash"]
        != nominal["final_evaluation"]["task_spec_hash"]
    )
    disturbed = json.loads(report.files["disturbed"][0].read_text())
    assert disturbed["final_evaluation"]["task"] == "grasp_disturbed"


def test_an_exported_policy_is_found_by_its_sidecar(tmp_path):
    from sdrl_bench.run.export import sidecar_path
    from sdrl_bench.run.robustness import _trained_task

    policy = tmp_path / "policy.onnx"
    policy.write_bytes(b"")
    with pytest.raises(FileNotFoundError, match="no sidecar"):
        _trained_task(policy)
    sidecar_path(policy).write_text(json.dumps({"task": {"name": "grasp_obstacle"}}))
    assert _trained_task(policy) == "grasp_obstacle"
