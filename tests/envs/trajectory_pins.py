"""The pinned trajectory of every task, and the tool that (re)writes the pins.

Each task rolls a fixed action sequence from a fixed seed (400 steps inside the action box,
then 200 outside it, resets included) and is fingerprinted by ``tests.trajectory.fingerprint``:
every observation, reward, flag and info entry, bit for bit. Same seed, same trajectory is the
task's contract, so a change to what a task computes fails here until its version is bumped
(``version`` in ``tasks/NAME.yaml``, a new id, pinned afresh). MuJoCo's and numpy's kernels
are fixed per CPU kind and release, so the pin is kept per ``(CPU kind, mujoco, numpy)``;
where the host's key has no pin the check skips and says how to add one.

Run ``python -m tests.envs.trajectory_pins`` to print this host's fingerprints, ``--write``
to add this host's key to the pins file (from an unchanged checkout). The tool refuses to
overwrite a different pin for the same task id.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

PINS_FILE = Path(__file__).with_name("trajectory_pins.json")
SEED = 7
INSIDE_STEPS, OUTSIDE_STEPS = 400, 200


def host_key() -> str:
    from importlib import metadata

    from sdrl_bench.config.cpu import this_cpu

    return (
        f"{this_cpu().label} | mujoco {metadata.version('mujoco')} | "
        f"numpy {metadata.version('numpy')}"
    )


def fingerprint(task: str) -> str:
    """SHA-256 of ``task``'s pinned rollout."""
    import sdrl_bench
    from tests.trajectory import fingerprint as digest
    from tests.trajectory import rollout, steps_from_here

    env = sdrl_bench.make(task)
    inside = rollout(env, seed=SEED, steps=INSIDE_STEPS)
    outside = np.random.default_rng(SEED).uniform(-3.0, 3.0, size=(OUTSIDE_STEPS, 4))
    return digest(inside + steps_from_here(env, outside))


def task_ids() -> dict[str, str]:
    """Task name -> its Gymnasium id (which carries its version)."""
    from sdrl_bench.envs.tasks.registry import all_specs

    return {name: spec.id for name, spec in sorted(all_specs().items())}


def load_pins() -> dict[str, Any]:
    return json.loads(PINS_FILE.read_text()) if PINS_FILE.is_file() else {}


def merge(pins: dict[str, Any], task_id: str, key: str, sha256: str) -> dict[str, Any]:
    """``pins`` with ``sha256`` added for ``key``; a clash within one task id is an error."""
    entry = dict(pins.get(task_id, {}))
    old = entry.get(key)
    if old is not None and old != sha256:
        raise SystemExit(
            f"{task_id}: its trajectory on {key} changed within one version; bump the task's "
            "version in tasks/NAME.yaml and pin it afresh"
        )
    entry[key] = sha256
    return {**pins, task_id: entry}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="add this host's pins to the file")
    args = parser.parse_args(argv)
    pins, key = load_pins(), host_key()
    for name, task_id in task_ids().items():
        sha256 = fingerprint(name)
        print(task_id, key, sha256)
        pins = merge(pins, task_id, key, sha256)
    if args.write:
        PINS_FILE.write_text(json.dumps(pins, indent=1, sort_keys=True) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
