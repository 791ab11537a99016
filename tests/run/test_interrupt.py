"""Ctrl-C (SIGINT) and SIGTERM during ``sdrl-bench run``: the run checkpoints, says how to
resume, exits 130 without a traceback; resuming continues from that step; a finished run is
left alone. Real signals, real subprocesses."""

from __future__ import annotations

import signal
import subprocess
import time
from pathlib import Path

import pytest

from sdrl_bench.config.files import read_json
from sdrl_bench.run.runner import Run
from tests.processes import run_cli_command
from tests.run.test_runner import small


def _start(out: Path, steps: int = 2000) -> subprocess.Popen:
    cmd = run_cli_command("tqc", out, steps, small("tqc"))
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for_training(out: Path, proc: subprocess.Popen, timeout_s: float = 120) -> None:
    deadline = time.time() + timeout_s
    while not (out / "tb").exists():  # the learner is built and learning
        assert proc.poll() is None, proc.communicate()
        assert time.time() < deadline, "training did not start"
        time.sleep(0.1)
    time.sleep(1.0)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_checkpoints_and_the_run_resumes_from_there(tmp_path, sig):
    out = tmp_path / "run"
    proc = _start(out)
    _wait_for_training(out, proc)
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, (stdout, stderr)
    assert "Traceback" not in stderr and "Traceback" not in stdout
    assert "stopping after this chunk of training" in stderr  # said at once, before the stop
    line = next(s for s in stdout.splitlines() if s.startswith("interrupted at step"))
    step = int(line.split("interrupted at step ")[1].split(";")[0])
    assert f"resume with: sdrl-bench run --resume {out}" in line
    assert read_json(out / "checkpoints" / "latest.json")["num_timesteps"] == step
    assert 0 < step < 2000 and not (out / "results.json").exists()
    if sig == signal.SIGTERM:
        return
    resumed = Run.resume(out)
    assert int(resumed.latest_checkpoint().name.split("_")[-1]) == step
    from sdrl_bench.cli.run import banner

    assert "the episode in progress continues" in banner(resumed, resumed=True)
    resumed.execute()
    results = read_json(out / "results.json")
    assert results["training"]["env_steps"] == 2000
    before = (out / "results.json").stat().st_mtime_ns
    again = subprocess.run(
        [*run_cli_command("tqc", out, 2000, {})[:3], "run", "--resume", str(out)],
        capture_output=True,
        text=True,
        check=True,
    )
    assert "already finished" in again.stdout and "--force" in again.stdout
    assert (out / "results.json").stat().st_mtime_ns == before


def test_a_second_ctrl_c_aborts_at_once(tmp_path):
    out = tmp_path / "run"
    proc = _start(out)
    _wait_for_training(out, proc)
    proc.send_signal(signal.SIGINT)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, (stdout, stderr)
    assert "Traceback" not in stderr and "Traceback" not in stdout
    assert "aborted" in stdout or "interrupted at step" in stdout  # the 2nd may land late


def test_resume_without_a_checkpoint_says_it_starts_from_zero(tmp_path):
    from sdrl_bench.cli.run import banner
    from sdrl_bench.run.runner import RunRequest

    run = Run.start(RunRequest("tqc", "grasp", config="smoke"), tmp_path / "run")
    text = banner(Run.resume(run.dir), resumed=True)
    assert "no checkpoint yet: starting from step 0" in text
    assert "sdrl/UR5eGrasp-v2" in text and "net_arch [256, 256]" in text
    assert "1000 env steps" in text
    assert "Ctrl-C stops within 64 env steps" in text


def test_the_banner_says_an_on_policy_learner_stops_after_its_rollout(tmp_path):
    from sdrl_bench.cli.run import banner
    from sdrl_bench.run.runner import RunRequest

    run = Run.start(RunRequest("ppo_lag", "grasp", config="smoke"), tmp_path / "run")
    rollout = run.baseline.hyperparameters["n_steps"]
    assert f"Ctrl-C stops after its rollout ({rollout} env steps at most)" in banner(run)


def test_the_first_signal_is_acknowledged_at_once_the_second_aborts():
    from sdrl_bench.run.interrupt import StopOnSignal

    heard: list[str] = []
    with StopOnSignal(notice=heard.append, chunk_steps=64) as signals:
        signal.raise_signal(signal.SIGINT)
        assert signals.requested and heard and "at most 64 env steps" in heard[0]
        with pytest.raises(KeyboardInterrupt):
            signal.raise_signal(signal.SIGINT)
