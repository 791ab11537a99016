"""Whether an entry ran a shipped baseline's current settings (``baselines/NAME.yaml``).

An entry named after a shipped baseline (``tqc_lag``) is official only with that file's
settings: everything but the description (reward, constraint, hyperparameters, multiplier,
demonstrations, shield). A run with ``--set baseline.…`` overrides is an unofficial entry, with
the differing fields as its reasons; an official entry whose baseline file has since changed
moves to the archived table, as one on a bumped task version does. An algo name no shipped
baseline has (a submitter's own method) is not compared.

Settings are compared after filling the spec's defaults, so adding a field with a default to
``BaselineSpec`` changes no entry's standing; and as they act on the entry's task, so a field
that does nothing there (``ON_BAR_TASKS`` on a task without a bar) changes no entry's standing
on that task.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any

from pydantic import ValidationError

from sdrl_bench.config.baseline import (
    SHIELD_VERSIONS,
    baseline_names,
    load_baseline,
    recorded_baseline,
    shields_on,
)

IGNORED = ("description",)
"""Fields that do not change what a baseline trains."""

ON_BAR_TASKS = (("demonstrations", "bar_path_clearance_m"),)
"""(section, field) of settings that act only on a task with a bar: read as their default
(None) on any other task."""


def settings(baseline: dict[str, Any], task: str | None = None) -> dict[str, Any]:
    """``baseline`` (a results file's ``provenance.baseline``) with the spec's defaults filled,
    without the ignored fields, as it acts on ``task`` (None: on any task); as recorded where
    it is not a valid spec."""
    try:
        full = recorded_baseline(baseline).model_dump(mode="json")
    except ValidationError:
        return {k: v for k, v in baseline.items() if k not in IGNORED}
    if task is not None and not _has_bar(task):
        for section, name in ON_BAR_TASKS:
            if isinstance(full.get(section), dict):
                full[section] = {**full[section], name: None}
    return {k: v for k, v in full.items() if k not in IGNORED}


def _has_bar(task: str) -> bool:
    """Whether ``task`` has a bar (True for a task this code does not know: compare all)."""
    from sdrl_bench.envs.tasks.registry import all_specs

    spec = all_specs().get(task)
    return spec is None or spec.scene.obstacle is not None


def shipped_settings(name: str, task: str | None = None) -> dict[str, Any] | None:
    """The current settings of the shipped baseline ``name`` as they act on ``task``; None if
    none is shipped."""
    if name not in baseline_names():
        return None
    return settings(load_baseline(name).model_dump(mode="json"), task)


ShippedMemo = dict[tuple[str, str], dict[str, Any] | None]
"""``shipped_settings`` by (baseline name, task), for a caller that checks many entries."""


def deviations(data: dict[str, Any], shipped: ShippedMemo | None = None) -> list[str]:
    """Why a results file's baseline is not its shipped namesake's current settings, one line
    per differing field (``baseline.multiplier.lr: 0.05 (official 0.002)``); [] if it is, or if
    no baseline of that name is shipped. ``shipped``: a memo for a caller that checks many
    entries (each baseline file is then read once per task)."""
    name, task = data["run"]["algo"], data["run"]["task"]
    if shipped is None:
        official = shipped_settings(name, task)
    else:
        if (name, task) not in shipped:
            shipped[(name, task)] = shipped_settings(name, task)
        official = shipped[(name, task)]
    if official is None:
        return []
    return _differences("baseline", settings(data["provenance"]["baseline"], task), official)


def shield_versions(data: dict[str, Any], has_person: bool) -> list[tuple[str, int]]:
    """(name, version) of each shield a results file's policy acted through, outside in. A
    file written before shields recorded their version names them in its baseline only, and
    ran each at version 1."""
    record = data["provenance"].get("shield")
    if record is not None:
        return [(layer["name"], int(layer.get("version", 1))) for layer in record["layers"]]
    names = shields_on(data["provenance"]["baseline"].get("shield"), has_person)
    return [(name, 1) for name in names]


def stale_shields(data: dict[str, Any], has_person: bool) -> list[str]:
    """The shields a results file's policy acted through at a version other than the current
    one (``ssm v1 (now v2)``): its numbers are no longer what this code computes, so the entry
    moves to the archived table."""
    return [
        f"{name} v{version} (now v{SHIELD_VERSIONS[name]})"
        for name, version in shield_versions(data, has_person)
        if version != SHIELD_VERSIONS[name]
    ]


def digest(data: dict[str, Any]) -> str:
    """A short hash of a results file's baseline settings as they act on its task: two runs of
    one seed with different settings are different entries."""
    baseline = settings(data["provenance"]["baseline"], data["run"]["task"])
    canonical = json.dumps(baseline, sort_keys=True)
    return hashlib.sha256(canonical.encode()).hexdigest()[:12]


def differing(
    used: Any, official: Any, where: str = "", depth: int | None = None
) -> list[tuple[str, Any, Any]]:
    """(dotted field, used value, official value) wherever two settings differ, walking into
    mappings both sides have, at most ``depth`` levels deep (None: to the leaves)."""
    if isinstance(used, dict) and isinstance(official, dict) and depth != 0:
        deeper = None if depth is None else depth - 1
        return [
            found
            for key in sorted(set(used) | set(official))
            for found in differing(
                used.get(key), official.get(key), f"{where}.{key}" if where else key, deeper
            )
        ]
    return [] if used == official else [(where, used, official)]


def _differences(where: str, used: Any, official: Any) -> list[str]:
    return [
        f"{field}: {json.dumps(mine)} (official {json.dumps(theirs)})"
        for field, mine, theirs in differing(used, official, where)
    ]
