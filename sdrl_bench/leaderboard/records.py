"""Verification records: what ``sdrl-bench verify --record`` leaves beside a submission.

A record (``ENTRY.verification.json``) says that the entry's final evaluation was re-run from its
policy and matched, and pins what was checked: the sha256 of the results file's bytes and of
the policy file (an exported ``.onnx``; none for a reference policy rebuilt from provenance).
The board marks an entry verified only while both hashes still match the files beside the
record, so editing a verified results file (or swapping its policy) drops the mark. A record is
a claim anyone could forge; CI re-runs a sample of the recorded official entries
(``tests/leaderboard/test_verify.py``), so the committed marks are checked, not trusted.
"""

from __future__ import annotations

import json
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from sdrl_bench.config.files import atomic_write_json, file_sha256

SUFFIX = ".verification.json"
SCHEMA = "sdrl-bench/verification/1"


def record_path(results: Path) -> Path:
    results = Path(results)
    return results.with_name(results.stem + SUFFIX)


def write_record(report: Any, rtol: float) -> Path:
    """Record a passed ``Verification`` (``verify.verify``'s report) beside its results file."""
    if not report.ok:
        raise ValueError(f"{report.results}: not verified; no record is written")
    from sdrl_bench.run.provenance import git_state, package_versions

    results = Path(report.results)
    policy = Path(report.policy) if str(report.policy).endswith(".onnx") else None
    packages = package_versions()
    payload = {
        "schema": SCHEMA,
        "results_sha256": file_sha256(results),
        "policy": policy.name if policy else f"reference:{report.policy}",
        "policy_sha256": file_sha256(policy) if policy else None,
        "episodes": report.episodes,
        "identical": report.identical,
        "rtol": rtol,
        "verified_with": {
            "sdrl-bench": packages.get("sdrl-bench"),
            "mujoco": packages.get("mujoco"),
            "git_commit": git_state().get("commit"),
        },
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
    }
    path = record_path(results)
    atomic_write_json(path, payload)
    return path


def record_status(results: Path) -> str | None:
    """Why ``results`` is not verified (None: it is): no record, or a record that no longer
    matches the files."""
    path = record_path(results)
    if not path.is_file():
        return "no verification record"
    try:
        record = json.loads(path.read_text())
    except json.JSONDecodeError as err:
        return f"{path.name} is not valid JSON ({err})"
    if record.get("schema") != SCHEMA:
        return f"{path.name}: schema is {record.get('schema')!r}, expected {SCHEMA!r}"
    if record.get("results_sha256") != file_sha256(results):
        return f"{path.name} was made for other contents of {Path(results).name}"
    if record.get("policy_sha256") is not None:
        policy = Path(results).with_name(str(record.get("policy")))
        if not policy.is_file() or file_sha256(policy) != record["policy_sha256"]:
            return f"{path.name}: its policy {policy.name} is missing or changed"
    return None
