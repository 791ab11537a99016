"""The pinned training trajectory of each learner family, and the tool that (re)writes the pins.

Each pinned baseline trains briefly from seed 0 on real physics through the runner
(the code path of every official run: chunks, callbacks, multipliers, evaluation), with the
baseline's own learner settings and only the budget shortened. Two fingerprints are taken:

- ``sha256``: the final parameters (every tensor of ``policy.pth``, bit for bit), the
  evaluations' episode records and the training cost. Bit-exact training is promised per
  kind of CPU (``config.cpu``) and torch build, so this pin is kept per
  ``(CPU kind, torch, matmul)``; where the host's key has no pin the exact check skips.
- ``summary``: per parameter tensor, its float64 sum of squares. It moves with a change to
  the maths more than with a change of kernels, so it is compared where the host's key has
  no exact pin (relative tolerance ``SUMMARY_RTOL``), a coarse check: it catches a learning
  rate 1 % off, not every change. Measured on ``tqc_lag`` (the most sensitive pin): oneDNN
  on an AVX-512 CPU in place of MKL on an AVX2 one moved small bias tensors by up to 2.0 %;
  ``learning_rate`` 1 % larger moved one by 9.4 %, ``tau`` 1 % larger by 2.4 % (missed).

Run ``python -m tests.algos.training_pins`` to print this host's fingerprints, ``--write``
to add this host's key to the pins file. The tool refuses to overwrite a different pin for the
same learner version: a change to training arithmetic bumps ``LearnerFamily.version``
(``sdrl_bench/algos/registry.py``) in the same commit, and the new version is pinned afresh.
"""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import sys
import tempfile
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

PINS_FILE = Path(__file__).with_name("training_pins.json")
SUMMARY_RTOL = 5e-2

FAST_PROTOCOL = {
    "protocol.eval_every_steps": 320,
    "protocol.eval_episodes": 1,
    "protocol.final_eval_episodes": 1,
    "protocol.torch_threads": 1,
}
_SMALL_BUFFER = {
    "baseline.hyperparameters.learning_starts": 64,
    "baseline.hyperparameters.buffer_size": 4096,
}
"""Budget only: the learner's own size and settings are the baseline file's."""
_PRICED_NEAR_A_PERSON = {
    # The person's task: separation events from the first steps (grasp has none in tqc's
    # first 640), so the multipliers price something; from 0 they would price nothing within
    # so short a budget: start them priced.
    "task": "grasp_human",
    "steps": 320,
    "overrides": {**_SMALL_BUFFER, "baseline.multiplier.init": 0.5},
}
PINNED: dict[str, dict[str, Any]] = {
    "tqc": {"steps": 320, "overrides": _SMALL_BUFFER},
    # The multipliers on the replayed rewards, and on the cost critic in the actor's loss.
    "tqc_lag": _PRICED_NEAR_A_PERSON,
    "tqc_lag_critic": _PRICED_NEAR_A_PERSON,
    # Behind the contact shield: the shield is part of the env the learner trains on.
    "tqc_shield": {"steps": 320, "overrides": _SMALL_BUFFER},
    "crossq": {"steps": 320, "overrides": _SMALL_BUFFER},
    "ppo_lag": {
        "steps": 512,
        "overrides": {
            "baseline.multiplier.init": 0.5,
            "baseline.hyperparameters.n_steps": 256,
            "baseline.hyperparameters.n_epochs": 2,
            "protocol.eval_every_steps": 512,
        },
    },
}
"""Baseline -> its pinned training budget: one per learner family and constraint path."""


def host_key(matmul: str | None) -> str:
    from importlib import metadata

    from sdrl_bench.config.cpu import this_cpu

    return f"{this_cpu().label} | torch {metadata.version('torch')} | {matmul or '-'}"


def _parameters(model_zip: Path) -> dict[str, np.ndarray]:
    import torch

    with zipfile.ZipFile(model_zip) as archive:
        state = torch.load(io.BytesIO(archive.read("policy.pth")), weights_only=True)
    return {name: tensor.numpy() for name, tensor in sorted(state.items())}


def fingerprint(baseline: str) -> dict[str, Any]:
    """Train ``baseline``'s pinned budget in a fresh folder; its fingerprints and host key."""
    from sdrl_bench.config.files import read_json
    from sdrl_bench.run.layout import latest_checkpoint
    from sdrl_bench.run.runner import RunRequest, run

    pin = PINNED[baseline]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        request = RunRequest(
            algo=baseline,
            task=pin.get("task", "grasp"),
            seed=0,
            config="smoke",
            steps=pin["steps"],
            overrides={**FAST_PROTOCOL, **pin["overrides"]},
        )
        results = read_json(run(request, out))
        checkpoint = latest_checkpoint(out)
        assert checkpoint is not None
        params = _parameters(checkpoint / "model.zip")
    learner = results["provenance"]["learner"]
    digest = hashlib.sha256()
    for name, values in params.items():
        digest.update(name.encode())
        digest.update(np.ascontiguousarray(values).tobytes())
    episodes = [point["episodes"] for point in results["curve"]]
    episodes.append(results["final_evaluation"]["episodes"])
    cost = results["training"]["cost"]
    digest.update(json.dumps([episodes, cost], sort_keys=True).encode())
    summary = {
        name: float(np.square(values, dtype=np.float64).sum()) for name, values in params.items()
    }
    return {
        "family": learner["family"],
        "version": learner["version"],
        "key": host_key(learner.get("matmul")),
        "sha256": digest.hexdigest(),
        "summary": summary,
        "training_cost": cost,
    }


def fingerprint_in_fresh_process(baseline: str) -> dict[str, Any]:
    """``fingerprint`` in a new Python process, as a real run trains: nothing another learner
    did in this process (torch.compile's caches, global generators) reaches it."""
    import subprocess

    out = subprocess.run(
        [sys.executable, "-m", "tests.algos.training_pins", "--json", baseline],
        capture_output=True,
        text=True,
        check=True,
        cwd=Path(__file__).resolve().parents[2],
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


def load_pins() -> dict[str, Any]:
    return json.loads(PINS_FILE.read_text()) if PINS_FILE.is_file() else {}


def merge(pins: dict[str, Any], baseline: str, found: dict[str, Any]) -> dict[str, Any]:
    """``pins`` with ``found`` added for this host; a clash within one version is an error."""
    entry = pins.get(baseline)
    if entry is None or entry["version"] != found["version"]:
        entry = {
            "family": found["family"],
            "version": found["version"],
            "summary": found["summary"],
            "training_cost": found["training_cost"],
            "sha256": {},
        }
    old = entry["sha256"].get(found["key"])
    if old is not None and old != found["sha256"]:
        raise SystemExit(
            f"{baseline}: training on {found['key']} changed within {found['family']} version "
            f"{found['version']}; bump the family's version in sdrl_bench/algos/registry.py "
            "and pin it afresh"
        )
    entry["sha256"] = {**entry["sha256"], found["key"]: found["sha256"]}
    return {**pins, baseline: entry}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="add this host's pins to the file")
    parser.add_argument("--json", action="store_true", help="print one baseline's fingerprint")
    parser.add_argument("baselines", nargs="*", default=list(PINNED))
    args = parser.parse_args(argv)
    if args.json:
        (baseline,) = args.baselines
        print(json.dumps(fingerprint(baseline)))
        return 0
    pins = load_pins()
    for baseline in args.baselines:
        found = fingerprint_in_fresh_process(baseline)
        print(baseline, found["family"], f"v{found['version']}", found["key"], found["sha256"])
        pins = merge(pins, baseline, found)
    if args.write:
        PINS_FILE.write_text(json.dumps(pins, indent=1, sort_keys=True) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
