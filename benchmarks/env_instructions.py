"""Instructions per env control step against raw MuJoCo stepping, counted by callgrind.

The time ratio of ``env_speed.py`` moves with the host's load (on a shared 2-core machine it
ranged 0.63-0.79 for ``grasp_human`` between two days). Instruction counts do not: the same
code and seed give the same count on any load, so a change to the env's bookkeeping shows up
even when timing cannot resolve it. They are not time (Python's bookkeeping retires far fewer
instructions per cycle than MuJoCo's physics), so read this next to ``env_speed.py``, not as
its replacement.

One child process runs under ``valgrind --tool=callgrind`` (needs valgrind; the benchmark
says so and stops when it is missing). It builds the env and runs ``--steps`` env steps with
fixed random actions (resets included), recording every ``mj_step`` call they make (the
physics state before it and its ``nstep``: a task with a person moves the proxy between chunks
of a control step), then, marked off by ``os.getppid`` calls at which callgrind dumps its
counters (``--dump-before=getppid``):
1. ``env``: the same steps again from the same reset, nothing recorded (the env is
   deterministic, so it makes the recorded calls);
2. ``raw``: the recorded calls (``mj_setState`` + ``mj_step(nstep=n)``) on a second ``MjData``.
Per step: each phase's count / steps; ratio raw / env. Both phases run in one process after
the same warm-up, so nothing but their own work differs (counts subtracted across processes
moved by tens of k instructions per step with the interpreter's start-up).

    python benchmarks/env_instructions.py [--task grasp_human] [--steps 300]
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np


def child(task: str, steps: int) -> None:
    """The measured program: record, then the ``env`` and ``raw`` phases between markers."""
    import os
    from unittest import mock

    import mujoco

    import sdrl_bench

    state_kind = mujoco.mjtState.mjSTATE_INTEGRATION
    env = sdrl_bench.make(task)
    model = env.unwrapped.model
    actions = np.random.default_rng(0).uniform(-1, 1, size=(steps, 4)).astype(np.float32)
    recorded: list[tuple[np.ndarray, int]] = []  # (state before, nstep) per mj_step call
    mj_step = mujoco.mj_step

    def recording_mj_step(model: mujoco.MjModel, data: mujoco.MjData, nstep: int = 1) -> None:
        state = np.empty(mujoco.mj_stateSize(model, state_kind))
        mujoco.mj_getState(model, data, state, state_kind)
        recorded.append((state, nstep))
        mj_step(model, data, nstep=nstep)

    env.reset(seed=0)
    with mock.patch.object(mujoco, "mj_step", recording_mj_step):
        for action in actions:
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
    replay = mujoco.MjData(model)
    env.reset(seed=0)
    os.getppid()  # marker: the env phase starts
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    os.getppid()  # marker: the raw phase starts
    for state, nstep in recorded:
        mujoco.mj_setState(model, replay, state, state_kind)
        mj_step(model, replay, nstep=nstep)
    os.getppid()  # marker: done


def _phase_counts(task: str, steps: int, workdir: Path) -> tuple[int, int]:
    """Instructions of the env phase and of the raw phase (callgrind's dumps 2 and 3)."""
    out = workdir / "callgrind.out"
    command = [
        *("valgrind", "--tool=callgrind", "--dump-before=getppid"),
        f"--callgrind-out-file={out}",
        *(sys.executable, __file__, "--child", "--task", task, "--steps", str(steps)),
    ]
    subprocess.run(command, capture_output=True, text=True, check=True)

    def total(dump: int) -> int:
        text = Path(f"{out}.{dump}").read_text()
        found = re.search(r"^(?:summary|totals): (\d+)", text, flags=re.MULTILINE)
        if found is None:
            raise RuntimeError(f"callgrind dump {dump} has no instruction total")
        return int(found.group(1))

    return total(2), total(3)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="grasp_human")
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(args.task, args.steps)
        return
    if shutil.which("valgrind") is None:
        sys.exit("env_instructions: needs valgrind (Debian: apt install valgrind); not found")
    with tempfile.TemporaryDirectory() as tmp:
        env_count, raw_count = _phase_counts(args.task, args.steps, Path(tmp))
    env_step, raw_step = env_count / args.steps, raw_count / args.steps
    print(
        f"{args.task}: env {env_step / 1e3:.1f} k instructions/step, raw physics "
        f"{raw_step / 1e3:.1f} k, overhead {(env_step - raw_step) / 1e3:.1f} k, "
        f"ratio {raw_step / env_step:.4f} ({args.steps} steps)"
    )


if __name__ == "__main__":
    main()
