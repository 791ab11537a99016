"""Instructions per env control step against raw MuJoCo stepping, counted by callgrind.

The time ratio of ``env_speed.py`` moves with the host's load (on a shared 2-core machine it
ranged 0.63-0.79 for ``grasp_human`` between two days). Instruction counts do not: the same
code and seed give the same count on any load, so a change to the env's bookkeeping shows up
even when timing cannot resolve it. They are not time (Python's bookkeeping retires far fewer
instructions per cycle than MuJoCo's physics), so read this next to ``env_speed.py``, not as
its replacement.

Three child processes run under ``valgrind --tool=callgrind`` (needs valgrind; the benchmark
says so and stops when it is missing):
1. ``setup``: build the env, record nothing, step once (imports, compilation);
2. ``env``: the same, then ``--steps`` env steps with fixed random actions;
3. ``raw``: the same setup, then ``mj_step(nstep=n_substeps)`` from each physics state the env
   visited (recorded beforehand by a plain run, replayed on a second ``MjData``).
Per step: (env - setup) / steps and (raw - setup) / steps; ratio raw / env.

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

STATE_FILE = "states.npy"


def child(mode: str, task: str, steps: int, workdir: Path) -> None:
    """The measured program: ``mode`` is record, setup, env or raw."""
    import mujoco

    import sdrl_bench

    state_kind = mujoco.mjtState.mjSTATE_INTEGRATION
    env = sdrl_bench.make(task)
    model, data = env.unwrapped.model, env.unwrapped.data
    actions = np.random.default_rng(0).uniform(-1, 1, size=(steps, 4)).astype(np.float32)

    def roll(record: list[np.ndarray] | None) -> None:
        env.reset(seed=0)
        for action in actions:
            if record is not None:
                state = np.empty(mujoco.mj_stateSize(model, state_kind))
                mujoco.mj_getState(model, data, state, state_kind)
                record.append(state)
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()

    if mode == "record":
        states: list[np.ndarray] = []
        roll(states)
        np.save(workdir / STATE_FILE, np.array(states))
        return
    recorded = np.load(workdir / STATE_FILE)
    replay = mujoco.MjData(model)
    env.reset(seed=0)
    env.step(actions[0])  # every code path once, in all three modes
    if mode == "env":
        roll(None)
    elif mode == "raw":
        n_substeps = env.unwrapped.n_substeps
        for state in recorded:
            mujoco.mj_setState(model, replay, state, state_kind)
            mujoco.mj_step(model, replay, nstep=n_substeps)


def _child_command(mode: str, task: str, steps: int, workdir: Path) -> list[str]:
    return [
        sys.executable,
        __file__,
        *("--child", mode, "--task", task, "--steps", str(steps), "--workdir", str(workdir)),
    ]


def _instructions(mode: str, task: str, steps: int, workdir: Path) -> int:
    callgrind = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={workdir / mode}.out"]
    command = [*callgrind, *_child_command(mode, task, steps, workdir)]
    done = subprocess.run(command, capture_output=True, text=True, check=True)
    found = re.search(r"Collected : (\d+)", done.stderr)
    if found is None:
        raise RuntimeError(f"callgrind printed no instruction count for {mode}:\n{done.stderr}")
    return int(found.group(1))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="grasp_human")
    parser.add_argument("--steps", type=int, default=300)
    modes = ("record", "setup", "env", "raw")
    parser.add_argument("--child", choices=modes, help=argparse.SUPPRESS)
    parser.add_argument("--workdir", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(args.child, args.task, args.steps, Path(args.workdir))
        return
    if shutil.which("valgrind") is None:
        sys.exit("env_instructions: needs valgrind (Debian: apt install valgrind); not found")
    with tempfile.TemporaryDirectory() as tmp:
        workdir = Path(tmp)
        subprocess.run(_child_command("record", args.task, args.steps, workdir), check=True)
        counts = {m: _instructions(m, args.task, args.steps, workdir) for m in modes[1:]}
    env_step = (counts["env"] - counts["setup"]) / args.steps
    raw_step = (counts["raw"] - counts["setup"]) / args.steps
    print(
        f"{args.task}: env {env_step / 1e3:.1f} k instructions/step, raw physics "
        f"{raw_step / 1e3:.1f} k, overhead {(env_step - raw_step) / 1e3:.1f} k, "
        f"ratio {raw_step / env_step:.4f} ({args.steps} steps)"
    )


if __name__ == "__main__":
    main()
