"""Results documents for leaderboard tests: official-protocol fakes built from the real task
specs and protocol (fast), and real runner output."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

from sdrl_bench.config.baseline import baseline_names, load_baseline
from sdrl_bench.config.protocol import load_protocol
from sdrl_bench.envs.tasks import all_specs
from sdrl_bench.scoring.metrics import json_summary, score_episodes
from tests.scoring.helpers import record


def official_doc(
    algo: str = "tqc",
    task: str = "grasp",
    seed: int = 0,
    success_every: int = 2,
    collision_at: int | None = 0,
    env_steps: int | None = None,
) -> dict[str, Any]:
    """Episode i succeeds when (i + seed) % success_every == 0 and collides when
    i % 10 == collision_at (never for None); trained for the task's official budget, or for
    ``env_steps``."""
    spec = all_specs()[task]
    protocol = load_protocol("default").for_task(task)
    if env_steps is not None:
        protocol = protocol.model_copy(update={"total_env_steps": env_steps})
    n = protocol.final_eval_episodes
    episodes = [
        record(
            ret=float(i % 7),
            success=(i + seed) % success_every == 0,
            collision=int(i % 10 == collision_at),
            coll_speed=0.3 if i % 10 == collision_at else None,
        )
        for i in range(n)
    ]
    block = {
        "task": task,
        "task_id": spec.id,
        "task_spec_hash": spec.spec_hash,
        "seeds": protocol.eval_seeds(n),
        "episodes": episodes,
    }
    return {
        "schema_version": 1,
        "run": {
            "algo": algo,
            "task": task,
            "task_id": spec.id,
            "task_version": spec.version,
            "seed": seed,
            "config": "default",
        },
        "provenance": {
            "packages": {"sdrl-bench": "0.1.0", "mujoco": "3.3.7"},
            "git": {"commit": None, "dirty": None},
            "hardware": {},
            "task_spec_hash": spec.spec_hash,
            "protocol": protocol.model_dump(mode="json"),
            "baseline": _baseline(algo),
        },
        "training": {"env_steps": protocol.total_env_steps},
        "curve": [
            {
                **copy.deepcopy(block),
                "seeds": protocol.eval_seeds(protocol.eval_episodes),
                "episodes": copy.deepcopy(episodes[: protocol.eval_episodes]),
                "env_steps": steps,
            }
            for steps in range(
                protocol.eval_every_steps,
                protocol.total_env_steps + 1,
                protocol.eval_every_steps,
            )
        ],
        "final_evaluation": block,
        "summary": json_summary(score_episodes(episodes)),
    }


def _baseline(algo: str) -> dict[str, Any]:
    """The shipped baseline's settings, as a run records them (a name none has: a method of
    its own, recorded here as tqc's settings under that name)."""
    shipped = algo if algo in baseline_names() else "tqc"
    return {**load_baseline(shipped).model_dump(mode="json"), "name": algo}


def write(path: Path, doc: dict[str, Any]) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc))
    return path
