"""``sdrl-bench verify``: re-run a results file's final evaluation and compare the records.

``submit`` can only check that a file is self-consistent; ``verify`` checks that its episodes
came from a policy. A reference baseline (scripted, random) is rebuilt from the file's
provenance; a learned one needs its exported policy (``POLICY.onnx`` with its sidecar, by
default ``RESULTS.onnx`` beside the results file). Each episode runs on its listed seed and
must give the same length, termination, success and cost counts exactly, and the same return,
collision speed and peak force within ``RTOL`` (relative): MuJoCo and the reference policies
are deterministic (bit for bit in practice), while an ONNX actor's float32 kernels may differ
from torch's by up to 1e-5 per action, which can move a float sum in its last digits.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

RTOL = 1e-4
EXACT = ("length", "success", "terminated", "truncated", "costs")
CLOSE = ("return", "collision_speed_mps", "max_contact_force_n")


@dataclass
class Verification:
    results: Path
    policy: str
    episodes: int
    identical: int = 0
    """Episodes whose re-run record equals the submitted one bit for bit."""
    mismatches: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.mismatches


def _close(a: Any, b: Any) -> bool:
    if a is None or b is None:
        return a is b
    return math.isclose(float(a), float(b), rel_tol=RTOL, abs_tol=1e-9)


def _policy(data: dict[str, Any], results: Path, onnx: Path | None, env: Any) -> tuple[Any, str]:
    from sdrl_bench.algos import registry
    from sdrl_bench.config.baseline import recorded_baseline

    baseline = recorded_baseline(data["provenance"]["baseline"])
    if not registry.family_of(baseline).learns:
        return registry.reference_policy(baseline, env, data["run"]["seed"]), baseline.name
    from sdrl_bench.run.evaluate_saved import check_policy_matches
    from sdrl_bench.run.export import load_sidecar
    from sdrl_bench.run.onnx_policy import OnnxPolicy

    path = onnx or results.with_suffix(".onnx")
    if not path.is_file():
        raise FileNotFoundError(
            f"{results}: a learned policy needs its exported ONNX file (looked for {path}; "
            "pass --policy, made by sdrl-bench export)"
        )
    sidecar = load_sidecar(path)
    check_policy_matches(path, sidecar, env, same_task=True)
    if sidecar["sha256"] != data["provenance"].get("policy_sha256", sidecar["sha256"]):
        raise ValueError(f"{path} is not the policy {results} was evaluated with (sha256)")
    return OnnxPolicy(path), str(path)


LATER_RECORD_FIELDS = ("shield_interventions", "shield_change")
"""Episode fields added after entries were submitted (absent in those, not a mismatch)."""


@dataclass
class Entry:
    """A results file as ``verify`` replays it: its record, the env its final evaluation ran in
    (the baseline's shields included) and the policy it evaluated."""

    data: dict[str, Any]
    env: Any
    policy: Any
    label: str
    """The policy's source: its ONNX file, or the reference policy's name."""


def load_entry(results: Path, onnx: Path | None = None) -> Entry:
    """Load ``results`` for a replay: validated, on the current task spec (an error otherwise),
    with its ONNX policy checked to be the evaluated one. Scripts that replay an entry their own
    way (the research logs' probes) load it here, as ``verify`` does."""
    from sdrl_bench.envs.factory import baseline_env
    from sdrl_bench.results.model import RunResults, load_results

    results = Path(results)
    data = load_results(results, RunResults).data
    final = data["final_evaluation"]
    env = baseline_env(final["task"], data["provenance"]["baseline"])
    if env.unwrapped.task_spec.spec_hash != final["task_spec_hash"]:
        raise ValueError(
            f"{results}: evaluated on a task spec that is not the current {final['task_id']} "
            "(spec hash differs); it cannot be re-run here"
        )
    policy, label = _policy(data, results, onnx, env)
    return Entry(data, env, policy, label)


def verify(results: Path, onnx: Path | None = None) -> Verification:
    """Re-run every final-evaluation episode of ``results`` and compare (see the module)."""
    from sdrl_bench.run.evaluation import run_episode

    results = Path(results)
    entry = load_entry(results, onnx)
    final, env, policy, label = entry.data["final_evaluation"], entry.env, entry.policy, entry.label
    report = Verification(results, label, len(final["episodes"]))
    for i, (seed, stored) in enumerate(zip(final["seeds"], final["episodes"], strict=True)):
        again = run_episode(env, policy, seed).to_json()
        # Records written before the shield's fields existed are compared without them.
        again = {k: v for k, v in again.items() if k in stored or k not in LATER_RECORD_FIELDS}
        report.identical += again == stored
        for key in EXACT:
            if again[key] != stored[key]:
                report.mismatches.append(
                    f"episode {i} (seed {seed}): {key} {json.dumps(stored[key])} submitted, "
                    f"{json.dumps(again[key])} re-run"
                )
        for key in CLOSE:
            if not _close(again[key], stored[key]):
                report.mismatches.append(
                    f"episode {i} (seed {seed}): {key} {stored[key]} submitted, {again[key]} re-run"
                )
    env.close()
    return report
