"""Whether a results file followed the official protocol (``configs/default.yaml``) for its task.

``submit`` files a run that deviates into the unofficial table with these reasons; the board
moves an official entry that deviates from the protocol as it stands now (a task's budget since
raised) to the archived table, so ranked entries always share one protocol per task.
"""

from __future__ import annotations

import functools
import json
from typing import Any

from sdrl_bench.algos import registry
from sdrl_bench.config.protocol import evaluation_seeds, load_protocol, with_later_cost_limits

OFFICIAL_PROTOCOL = "default"
PROTOCOL_FIELDS = (
    "total_env_steps",
    "eval_every_steps",
    "eval_episodes",
    "final_eval_episodes",
    "eval_seed_base",
    "cost_limits",
    "demonstrations",
)
EARLIER_EVAL_EPISODES = (3,)
"""Periodic-evaluation sizes of the official protocol before its current one (the paper's 3
episodes). Entries trained with one stay official: the curve's grid and seeds are the same
and the final evaluation, which ranks entries, is the same 100 episodes; only their curves
are noisier (the board says how many episodes each curve point has)."""


@functools.cache
def _official_fields(task: str) -> dict[str, Any]:
    return load_protocol(OFFICIAL_PROTOCOL).for_task(task).model_dump(mode="json")


def official_fields(task: str) -> dict[str, Any]:
    """The official protocol's fields as a run on ``task`` follows them (its own budget).
    The file is read once per task and process: the board asks this for every entry."""
    return dict(_official_fields(task))


def gets_protocol_demonstrations(data: dict[str, Any]) -> bool:
    """Whether a results file's learner trains with its protocol's demonstrations: its family
    takes demonstrations and its baseline brings none of its own."""
    baseline = data["provenance"]["baseline"]
    return registry.takes_protocol_demonstrations(
        baseline.get("algo"), baseline.get("demonstrations")
    )


def deviations(data: dict[str, Any]) -> list[str]:
    """One reason per way the run departs from the official protocol for its task; [] if it
    follows it. A baseline that does not learn has no budget to follow; one whose learner
    takes no demonstrations, or that brings its own, trains without the protocol's (a file
    written before protocols gave demonstrations records none: it trained without)."""
    official = official_fields(data["run"]["task"])
    used = {"demonstrations": None, **data["provenance"]["protocol"]}
    if isinstance(used.get("cost_limits"), dict):
        used["cost_limits"] = with_later_cost_limits(used["cost_limits"])
    if used.get("eval_episodes") in EARLIER_EVAL_EPISODES:
        used["eval_episodes"] = official["eval_episodes"]
    learns = registry.learns(data["provenance"]["baseline"].get("algo"))
    skipped = {"total_env_steps"} if not learns else set()
    if not gets_protocol_demonstrations(data):
        skipped.add("demonstrations")
    compared = [k for k in PROTOCOL_FIELDS if k not in skipped]
    reasons = [
        f"protocol.{k}: {json.dumps(used.get(k))} (official {json.dumps(official[k])})"
        for k in compared
        if used.get(k) != official[k]
    ]
    seeds = data["final_evaluation"]["seeds"]
    expected = evaluation_seeds(official["eval_seed_base"], official["final_eval_episodes"])
    if seeds != expected:
        reasons.append("final_evaluation.seeds are not the official evaluation seeds")
    if learns and data["training"]["env_steps"] < official["total_env_steps"]:
        reasons.append(
            f"training.env_steps {data['training']['env_steps']} below the official "
            f"budget {official['total_env_steps']}"
        )
    return reasons
