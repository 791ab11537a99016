"""Start a training subprocess and kill it, hard, once it has written a checkpoint."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from sdrl_bench.config.files import read_json


def run_cli_command(algo: str, out: Path, steps: int, overrides: dict) -> list[str]:
    """``python -m sdrl_bench.cli run`` for a smoke-protocol run of ``algo`` on grasp."""
    cmd = [
        sys.executable,
        "-m",
        "sdrl_bench.cli",
        "run",
        "--algo",
        algo,
        "--task",
        "grasp",
        "--seed",
        "0",
        "--config",
        "smoke",
        "--steps",
        str(steps),
        "--out",
        str(out),
    ]
    for key, value in overrides.items():
        cmd += ["--set", f"{key}={value}"]
    return cmd


def kill_after_checkpoint(
    cmd: list[str], run_dir: Path, min_steps: int = 1, timeout_s: float = 240
) -> int:
    """Run ``cmd`` until ``run_dir`` has a checkpoint of at least ``min_steps`` env steps, then
    SIGKILL its whole process group; return the checkpoint's step count."""
    proc = subprocess.Popen(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    pointer = Path(run_dir) / "checkpoints" / "latest.json"
    deadline = time.time() + timeout_s
    try:
        while time.time() < deadline:
            if pointer.is_file() and read_json(pointer)["num_timesteps"] >= min_steps:
                break
            time.sleep(0.2)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    return int(read_json(pointer)["num_timesteps"])
