"""Builds the results document of a run or of ``sdrl-bench eval`` from what the run measured.

The format is owned by ``sdrl_bench.results.model`` (read its docstring for the sections):
every document built here is validated against ``RunResults`` before it is returned, so the
writer cannot drift from the readers or from the printed JSON Schema. A collision-speed profile
is the TCP speed around an episode's first collision-type event, ``before`` steps of it
preceding the event.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from sdrl_bench.results.model import SCHEMA_VERSION, RunResults, validate
from sdrl_bench.run.evaluation import PROFILE_BEFORE, EpisodeRecord
from sdrl_bench.run.provenance import provenance
from sdrl_bench.scoring.metrics import json_summary, score_episodes


def results_document(
    *,
    run: dict[str, Any],
    spec: Any,
    seed: int,
    protocol_name: str,
    provenance_extra: dict[str, Any],
    training: dict[str, Any],
    curve: list[dict[str, Any]],
    final: dict[str, Any],
) -> dict[str, Any]:
    """A complete results file: run identity for ``spec`` (a TaskSpec), this machine's
    provenance, and the summary the leaderboard recomputes from the final records."""
    document = {
        "schema_version": SCHEMA_VERSION,
        "run": {
            "algo": run.pop("algo"),
            "task": spec.name,
            "task_id": spec.id,
            "task_version": spec.version,
            "seed": seed,
            "config": protocol_name,
            **run,
        },
        "provenance": {
            **provenance(git=provenance_extra.get("git")),
            "task_spec_hash": spec.spec_hash,
            **provenance_extra,
        },
        "training": training,
        "curve": curve,
        "final_evaluation": final,
        "summary": json_summary(score_episodes(final["episodes"])),
    }
    validate(document, f"the results document of {document['run']['algo']}", RunResults)
    return document


def training_block(
    env_steps: int,
    timings_s: dict[str, float],
    cost: dict[str, int] | None,
    resumes: list[dict[str, Any]] | None = None,
) -> dict[str, Any]:
    """The ``training`` section; ``cost`` None for policies that do not train; ``resumes``
    the run's resumes from checkpoints (``from_steps``, ``exact``: whether the resumed run
    went on as the uninterrupted one, and if not, ``reason``)."""
    block: dict[str, Any] = {"env_steps": env_steps, "timings_s": timings_s}
    if cost is not None:
        block["cost"] = cost
        block["cost_rate"] = {k: v / env_steps if env_steps else 0.0 for k, v in cost.items()}
    if resumes:
        block["resumes"] = resumes
    return block


def evaluation_block(
    task_name: str, env: Any, seeds: Sequence[int], records: Sequence[EpisodeRecord]
) -> dict[str, Any]:
    spec = env.unwrapped.task_spec
    return {
        "task": task_name,
        "task_id": spec.id,
        "task_spec_hash": spec.spec_hash,
        "seeds": list(seeds),
        "episodes": [r.to_json() for r in records],
        "collision_speed_profiles": [
            {
                "episode": i,
                "before": min(len(r.collision_profile), PROFILE_BEFORE + 1) - 1,
                "speeds_mps": r.collision_profile,
            }
            for i, r in enumerate(records)
            if r.collision_profile is not None
        ],
    }
