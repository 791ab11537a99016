"""``sdrl-bench export``: a trained run's deterministic actor as ONNX, with a JSON sidecar.

The graph maps ``observation`` (float32, shape [batch, obs_dim], the task's observation vector,
no normalisation: SB3 feeds it raw) to ``action`` (float32, [batch, 4], in [-1, 1]). A robot
controller calls it at the task's control rate (20 Hz): ``a[:3] * control.max_tcp_step_m`` is
the TCP displacement for the next step (m, task frame), ``a[3] > 0`` commands the gripper
closed. The sidecar (``POLICY.onnx.json`` beside ``POLICY.onnx``) holds the task id, version and
spec hash, the observation and action layouts with units, the rate, and the training run's
provenance, so the file says what it is without the run folder.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import Any

from sdrl_bench.algos import registry
from sdrl_bench.config.files import atomic_write_json, file_sha256, read_json
from sdrl_bench.envs.factory import observation_layout
from sdrl_bench.run.layout import checkpoint_steps
from sdrl_bench.run.provenance import provenance

FORMATS = ("onnx",)
OPSET = 17
INPUT, OUTPUT = "observation", "action"


def sidecar_path(policy: Path) -> Path:
    """``POLICY.onnx.json``: beside the policy, and never taken for a results file."""
    policy = Path(policy)
    return policy.with_name(policy.name + ".json")


def export_policy(source: Path, out: Path, fmt: str = "onnx") -> tuple[Path, Path]:
    """Write ``out`` (the ONNX actor) and its sidecar from a run folder or checkpoint folder;
    return both paths. Reference policies (scripted, random) have no network to export."""
    import torch

    from sdrl_bench.run.evaluate_saved import locate

    if fmt not in FORMATS:
        raise ValueError(f"unknown export format {fmt!r}; valid formats: {', '.join(FORMATS)}")
    out = Path(out)
    if out.suffix != ".onnx":
        raise ValueError(f"--out {out}: an ONNX file name ends in .onnx")
    if not out.parent.is_dir():
        raise ValueError(f"--out {out}: folder {out.parent} does not exist")
    run, checkpoint = locate(Path(source))
    family = registry.family_of(run.baseline)
    if family.actor is None or not family.learns:
        raise ValueError(f"baseline {run.baseline.name} has no learned network to export")
    if checkpoint is None:
        raise FileNotFoundError(f"{run.dir} has no checkpoint yet")
    env = run.make_env()
    model = registry.load_learner(run.baseline, str(checkpoint / "model.zip"), env)
    actor = family.actor(model)
    obs_dim = int(env.observation_space.shape[0])
    example = torch.zeros(1, obs_dim, dtype=torch.float32)
    tmp = out.with_name(f".{out.name}.tmp")
    # The TorchScript exporter: the torch.export-based one needs onnxscript and an onnx that
    # needs numpy 2, which robosuite's mink does not support. It is deprecated, not removed.
    with torch.no_grad(), warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=DeprecationWarning)
        torch.onnx.export(
            actor,
            (example,),
            str(tmp),
            input_names=[INPUT],
            output_names=[OUTPUT],
            dynamic_axes={INPUT: {0: "batch"}, OUTPUT: {0: "batch"}},
            opset_version=OPSET,
            dynamo=False,
        )
    tmp.replace(out)
    spec = env.unwrapped.task_spec
    results = run.dir / "results.json"
    atomic_write_json(
        sidecar_path(out),
        {
            "format": "onnx",
            "opset": OPSET,
            "sha256": file_sha256(out),
            "bytes": out.stat().st_size,
            "input": {"name": INPUT, "dtype": "float32", "shape": ["batch", obs_dim]},
            "output": {"name": OUTPUT, "dtype": "float32", "shape": ["batch", 4]},
            "task": {
                "name": run.task_name,
                "id": spec.id,
                "version": spec.version,
                "task_spec_hash": spec.spec_hash,
                "overrides": run.task_overrides,
            },
            "control_rate_hz": spec.sim.control_freq_hz,
            "observation": observation_layout(env),
            "action": [
                {
                    "name": "tcp_step",
                    "start": 0,
                    "stop": 3,
                    "unit": "1 (x max_tcp_step_m m)",
                    "meaning": "TCP displacement for the next control step, task frame, "
                    f"scaled by control.max_tcp_step_m = {spec.control.max_tcp_step_m} m",
                },
                {
                    "name": "gripper",
                    "start": 3,
                    "stop": 4,
                    "unit": "1",
                    "meaning": "> 0 commands the gripper closed"
                    if spec.control.gripper_action == "sign"
                    else "closure target in (0, 1]; <= 0 opens fully",
                },
            ],
            "training_run": {
                "baseline": run.meta["baseline"],
                "protocol": run.meta["protocol"],
                "seed": run.seed,
                "checkpoint": str(checkpoint),
                "env_steps": checkpoint_steps(checkpoint),
                "results_provenance": read_json(results)["provenance"]
                if results.is_file()
                else None,
            },
            "exported_by": provenance(),
        },
    )
    env.close()
    return out, sidecar_path(out)


def load_sidecar(policy: Path) -> dict[str, Any]:
    path = sidecar_path(policy)
    if not path.is_file():
        raise FileNotFoundError(f"{policy}: no sidecar {path} (export writes both)")
    return json.loads(path.read_text())
