"""Sweeps: a tiny grid on both backends, idempotent re-runs, resume after a kill, retries."""

from __future__ import annotations

import importlib.util
import time

import pytest

from sdrl_bench.cli import main
from sdrl_bench.config.files import read_json
from sdrl_bench.config.paths import data_dir
from sdrl_bench.config.sweep_spec import load_sweep
from sdrl_bench.config.task_spec import SpecError
from sdrl_bench.results.model import load_results
from sdrl_bench.sweep import SweepSpec, parse_seeds, run_sweep
from sdrl_bench.sweep.backends import LocalBackend, RayBackend, make_backend
from sdrl_bench.sweep.grid import expand_grid
from tests.processes import kill_after_checkpoint, run_cli_command
from tests.run.test_runner import FAST, SMALL_TQC

GRID_OVERRIDES = {**FAST, **SMALL_TQC}


def tiny(algos=("tqc", "random"), seeds=(0, 1), steps=300, **kw) -> SweepSpec:
    return SweepSpec(
        algos=tuple(algos),
        tasks=("grasp",),
        seeds=tuple(seeds),
        config="smoke",
        steps=steps,
        overrides=dict(GRID_OVERRIDES),
        **kw,
    )


def test_parse_seeds():
    assert parse_seeds("0-4") == (0, 1, 2, 3, 4)
    assert parse_seeds("0,2,5") == (0, 2, 5)
    assert parse_seeds("0-1,7,1") == (0, 1, 7)
    for bad in ("", "4-1", "a", "-1"):
        with pytest.raises(ValueError, match="invalid --seeds"):
            parse_seeds(bad)


def test_unknown_names_fail_before_anything_starts(tmp_path):
    with pytest.raises(SpecError, match="unknown algorithm 'sacc'"):
        run_sweep(tiny(algos=("random", "sacc")), tmp_path / "sw", LocalBackend(1))
    with pytest.raises(ValueError, match="unknown task 'grab'"):
        run_sweep(
            SweepSpec(algos=("random",), tasks=("grab",), seeds=(0,)),
            tmp_path / "sw",
            LocalBackend(1),
        )
    assert not (tmp_path / "sw").exists()


def test_zero_workers_is_an_error(capsys):
    with pytest.raises(ValueError, match="at least 1"):
        make_backend("local", 0)
    assert (
        main(["sweep", "--algos", "random", "--tasks", "grasp", "--seeds", "0", "--workers", "0"])
        == 2
    )
    assert "--workers must be at least 1" in capsys.readouterr().out


def test_local_grid_runs_and_a_rerun_does_no_work(tmp_path):
    out = tmp_path / "sw"
    result = run_sweep(tiny(), out, LocalBackend(2))
    assert len(result.done) == 4 and not result.failed
    submitted = sorted(p.name for p in result.submit_dir.iterdir())
    assert submitted == [
        "grasp__random__seed0.json",
        "grasp__random__seed1.json",
        "grasp__tqc__seed0.json",
        "grasp__tqc__seed0.onnx",  # a learned cell's exported policy and sidecar travel along
        "grasp__tqc__seed0.onnx.json",
        "grasp__tqc__seed1.json",
        "grasp__tqc__seed1.onnx",
        "grasp__tqc__seed1.onnx.json",
    ]
    stamps = {p: p.stat().st_mtime_ns for p in out.rglob("results.json")}
    again = run_sweep(tiny(), out, LocalBackend(2))
    assert {r.status for r in again.runs} == {"cached"}
    assert {p: p.stat().st_mtime_ns for p in out.rglob("results.json")} == stamps


def test_a_run_killed_mid_way_is_resumed_by_the_next_sweep(tmp_path):
    out = tmp_path / "sw"
    cell = out / "grasp" / "tqc" / "seed0"
    cmd = run_cli_command("tqc", cell, 600, GRID_OVERRIDES)
    kill_after_checkpoint(cmd, cell)
    assert not (cell / "results.json").exists()
    result = run_sweep(tiny(algos=("tqc",), seeds=(0,), steps=600), out, LocalBackend(1))
    assert [r.status for r in result.runs] == ["done"]
    steps = [b["env_steps"] for b in load_results(cell / "results.json").curve]
    assert steps == [150, 300, 450, 600]
    assert read_json(cell / "run.json")["request"]["steps"] == 600


def test_a_failing_run_is_retried_then_reported_while_the_others_go_on(tmp_path):
    spec = SweepSpec(
        algos=("tqc", "random"),
        tasks=("grasp",),
        seeds=(0,),
        config="smoke",
        steps=200,
        retries=1,
        # Valid for the grid (a free-form hyperparameter), refused by TQC when its run starts.
        overrides={**FAST, "baseline.hyperparameters.not_a_tqc_argument": 1},
    )
    result = run_sweep(spec, tmp_path / "sw", LocalBackend(2))
    by_algo = {r.algo: r for r in result.runs}
    assert by_algo["random"].status == "done"
    assert by_algo["tqc"].status == "failed" and by_algo["tqc"].attempts == 2
    assert "exit code" in by_algo["tqc"].error


def test_ctrl_c_stops_a_sweep_with_checkpoints_and_the_same_command_resumes(tmp_path):
    """A real SIGINT to ``sdrl-bench sweep`` reaches each run once (runs have their own
    sessions): every run checkpoints, the sweep exits 130 with the resume hint, and running the
    same command again finishes the grid from those checkpoints."""
    import signal
    import subprocess
    import sys

    out = tmp_path / "sw"
    sets = [arg for key, value in GRID_OVERRIDES.items() for arg in ("--set", f"{key}={value}")]
    cmd = [sys.executable, "-m", "sdrl_bench.cli", "sweep", "--algos", "tqc", "--tasks", "grasp"]
    cmd += ["--seeds", "0-1", "--config", "smoke", "--steps", "1500", "--workers", "2"]
    cmd += ["--out", str(out), *sets]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    cells = [out / "grasp" / "tqc" / f"seed{s}" for s in (0, 1)]
    deadline = time.time() + 120
    while not all((c / "tb").exists() for c in cells):
        assert proc.poll() is None and time.time() < deadline, proc.communicate()
        time.sleep(0.2)
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, (stdout, stderr)
    assert "re-run the same sdrl-bench sweep command" in stdout
    assert "Traceback" not in stderr
    for cell in cells:
        steps = read_json(cell / "checkpoints" / "latest.json")["num_timesteps"]
        assert 0 < steps < 1500 and not (cell / "results.json").exists()
        assert "interrupted at step" in (out / "logs" / f"grasp__tqc__{cell.name}.log").read_text()
    again = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stdout[-2000:]
    for cell in cells:
        assert load_results(cell / "results.json").env_steps == 1500


# A module-level importorskip would skip every test above too where Ray is missing.
needs_ray = pytest.mark.skipif(
    importlib.util.find_spec("ray") is None, reason="the ray extra is not installed"
)


@needs_ray
def test_ray_backend_runs_the_tiny_grid(tmp_path):
    spec = SweepSpec(
        algos=("random", "scripted"),
        tasks=("grasp",),
        seeds=(0, 1),
        config="smoke",
        overrides={"protocol.final_eval_episodes": 2},
    )
    result = run_sweep(spec, tmp_path / "sw", RayBackend(2))
    assert len(result.done) == 4 and not result.failed
    seeds = {
        r.seed: load_results(r.out / "results.json") for r in result.runs if r.algo == "random"
    }
    assert seeds[0].episodes != seeds[1].episodes  # run seeds matter for the random policy


@needs_ray
def test_unreachable_ray_address_fails_within_seconds():
    start = time.monotonic()
    with pytest.raises(ConnectionError, match="unreachable"):
        RayBackend(1, address="ray://127.0.0.1:1")
    assert time.monotonic() - start < 10


@pytest.mark.parametrize(
    "name", sorted(p.name for p in (data_dir("configs") / "sweeps").glob("*.yaml"))
)
def test_every_shipped_sweep_resolves_before_anything_runs(name, tmp_path):
    """A shipped grid names only real baselines, tasks and settings: expanding it resolves
    every cell (a bad name fails here, not hours into a sweep)."""
    spec = load_sweep(data_dir("configs") / "sweeps" / name)
    runs = expand_grid(spec, tmp_path)
    assert len(runs) == len(spec.algos) * len(spec.tasks) * len(spec.seeds)
