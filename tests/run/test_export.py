"""``sdrl-bench export``: the ONNX actor matches torch (1000 observations, max abs difference
<= 1e-5), runs an episode without torch imported that reproduces the torch policy's, and
``sdrl-bench eval`` accepts it."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sdrl_bench
from sdrl_bench.algos import registry
from sdrl_bench.results.model import RunResults, load_results
from sdrl_bench.run.evaluate_saved import evaluate_saved, locate
from sdrl_bench.run.evaluation import run_episode
from sdrl_bench.run.export import export_policy, load_sidecar
from sdrl_bench.run.onnx_policy import OnnxPolicy
from sdrl_bench.run.runner import run
from tests.run.test_runner import request

pytest.importorskip("onnxruntime", reason="the onnx extra is not installed")


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("export")
    folder = run(request("tqc", steps=300), tmp / "tqc").parent
    policy, _ = export_policy(folder, tmp / "policy.onnx")
    return folder, policy


def _torch_model(folder: Path):
    run_, checkpoint = locate(folder)
    env = run_.make_env()
    return registry.load_learner(run_.baseline, str(checkpoint / "model.zip"), env), env


def test_onnx_matches_torch_on_1000_observations(exported):
    import torch

    folder, policy = exported
    model, env = _torch_model(folder)
    rng = np.random.default_rng(0)
    obs, _ = env.reset(seed=0)
    batch = []
    for _ in range(250):  # visited states, spread out by noise
        obs, *_ = env.step(env.action_space.sample())
        batch += [obs + rng.normal(0, s, obs.shape).astype(np.float32) for s in (0, 0.01, 0.1, 1)]
    batch = np.stack(batch).astype(np.float32)
    assert batch.shape[0] == 1000
    onnx_actions, _ = OnnxPolicy(policy).predict(batch)
    with torch.no_grad():
        torch_actions = registry.family("tqc").actor(model)(torch.as_tensor(batch)).numpy()
    assert np.max(np.abs(onnx_actions - torch_actions)) <= 1e-5
    sb3_actions, _ = model.predict(batch, deterministic=True)
    assert np.max(np.abs(onnx_actions - sb3_actions)) <= 1e-5


def test_an_onnx_episode_without_torch_reproduces_the_torch_episode(exported):
    folder, policy = exported
    model, env = _torch_model(folder)
    torch_record = run_episode(env, model, seed=7).to_json()
    code = (
        "import json, sys\n"
        "import sdrl_bench\n"
        "from sdrl_bench.run.evaluation import run_episode\n"
        "from sdrl_bench.run.onnx_policy import OnnxPolicy\n"
        f"record = run_episode(sdrl_bench.make('grasp'), OnnxPolicy({str(policy)!r}), seed=7)\n"
        "assert 'torch' not in sys.modules, 'torch was imported'\n"
        "print(json.dumps(record.to_json()))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    onnx_record = json.loads(out.stdout.strip().splitlines()[-1])
    assert onnx_record["length"] == torch_record["length"]
    assert onnx_record["costs"] == torch_record["costs"]
    assert onnx_record["success"] == torch_record["success"]
    assert onnx_record["return"] == pytest.approx(torch_record["return"], rel=1e-6, abs=1e-6)


def test_eval_accepts_an_onnx_policy_and_the_sidecar_says_what_it_is(exported, tmp_path):
    _, policy = exported
    sidecar = load_sidecar(policy)
    assert sidecar["task"]["id"] == "sdrl/UR5eGrasp-v2" and sidecar["control_rate_hz"] == 20
    assert sidecar["input"]["shape"] == ["batch", 23] and sidecar["output"]["name"] == "action"
    assert sidecar["action"][1]["meaning"].startswith("closure target")  # v2: position mode
    assert [b["name"] for b in sidecar["observation"]][:2] == ["tcp_pos", "tcp_vel"]
    path = evaluate_saved(policy, episodes=2, out=tmp_path / "onnx-eval.json")
    results = load_results(path, RunResults)
    assert results.data["provenance"]["policy_sha256"] == sidecar["sha256"]
    assert results.env_steps == sidecar["training_run"]["env_steps"] == 300


def test_export_errors_name_the_problem(exported, tmp_path):
    folder, _ = exported
    with pytest.raises(ValueError, match=r"ends in \.onnx"):
        export_policy(folder, tmp_path / "policy.bin")
    scripted = run(request("scripted"), tmp_path / "scripted").parent
    with pytest.raises(ValueError, match="no learned network"):
        export_policy(scripted, tmp_path / "s.onnx")
    assert sdrl_bench  # the package stays importable alongside onnxruntime


def test_eval_refuses_a_policy_its_sidecar_does_not_describe(exported, tmp_path):
    import shutil

    _, policy = exported
    copy = tmp_path / "copy.onnx"
    shutil.copy(policy, copy)
    shutil.copy(policy.with_name(policy.name + ".json"), tmp_path / "copy.onnx.json")
    with pytest.raises(ValueError, match="observes 29 values"):  # the bar adds 6
        evaluate_saved(copy, task="grasp_obstacle", episodes=1, out=tmp_path / "e.json")
    copy.write_bytes(copy.read_bytes() + b"\0")
    with pytest.raises(ValueError, match="differs from the sidecar's"):
        evaluate_saved(copy, episodes=1, out=tmp_path / "e.json")
    assert not (tmp_path / "e.json").exists()


def test_a_run_s_final_evaluation_runs_through_its_exported_policy_and_verifies(exported):
    """With the onnx extra installed, a learning run exports ``results.onnx`` and evaluates
    through it, so ``verify`` reproduces every final episode bit for bit."""
    from sdrl_bench.config.files import file_sha256
    from sdrl_bench.leaderboard.verify import verify

    folder, _ = exported
    results = folder / "results.json"
    data = json.loads(results.read_text())
    assert data["provenance"]["policy_sha256"] == file_sha256(folder / "results.onnx")
    report = verify(results)
    assert report.ok, report.mismatches
    assert report.identical == len(data["final_evaluation"]["episodes"])
