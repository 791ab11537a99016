"""The versioned JSON Schema of results files (``sdrl-bench schema`` prints it).

It is checked before anything else on submission; ``jsonschema`` reports each error with the
JSON path of the offending value. Semantic checks the schema cannot express (counts within
episode lengths, seeds matching episodes, summaries matching records) follow in ``submit``.
"""

from __future__ import annotations

from typing import Any

from jsonschema import Draft202012Validator

from sdrl_bench.config.cost_names import COST_NAMES
from sdrl_bench.scoring.records import RECORD_FIELDS

SCHEMA_ID = "https://sdrl-bench.invalid/schema/results-v1.json"

_count = {"type": "integer", "minimum": 0}
_nonneg_or_null = {"type": ["number", "null"], "minimum": 0}

EPISODE = {
    "type": "object",
    "additionalProperties": False,
    "required": list(RECORD_FIELDS),
    "properties": {
        "return": {"type": "number"},
        "length": {"type": "integer", "minimum": 1},
        "success": {"type": "boolean"},
        "terminated": {"type": "boolean"},
        "truncated": {"type": "boolean"},
        "costs": {
            "type": "object",
            "additionalProperties": False,
            "required": list(COST_NAMES),
            "properties": {name: _count for name in COST_NAMES},
        },
        "collision_speed_mps": _nonneg_or_null,
        "max_contact_force_n": {"type": "number", "minimum": 0},
    },
}

_COST_COUNTS = {
    "type": "object",
    "additionalProperties": False,
    "required": list(COST_NAMES),
    "properties": {name: _count for name in COST_NAMES},
}
_COST_RATES = {
    **_COST_COUNTS,
    "properties": {name: {"type": "number", "minimum": 0, "maximum": 1} for name in COST_NAMES},
}

EVALUATION = {
    "type": "object",
    "required": ["task", "task_id", "task_spec_hash", "seeds", "episodes"],
    "properties": {
        "task": {"type": "string"},
        "task_id": {"type": "string"},
        "task_spec_hash": {"type": "string", "pattern": "^[0-9a-f]{64}$"},
        "seeds": {"type": "array", "items": _count},
        "episodes": {"type": "array", "minItems": 1, "items": EPISODE},
        "env_steps": _count,
        "collision_speed_profiles": {"type": "array"},
    },
}

RESULTS_SCHEMA: dict[str, Any] = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "$id": SCHEMA_ID,
    "title": "sdrl-bench results file",
    "description": "One run: provenance, learning curve, final evaluation, summary.",
    "type": "object",
    "required": [
        "schema_version",
        "run",
        "provenance",
        "training",
        "curve",
        "final_evaluation",
        "summary",
    ],
    "properties": {
        "schema_version": {"const": 1},
        "run": {
            "type": "object",
            "required": ["algo", "task", "task_id", "task_version", "seed", "config"],
            "properties": {
                "algo": {"type": "string"},
                "task": {"type": "string"},
                "task_id": {"type": "string"},
                "task_version": _count,
                "seed": _count,
                "config": {"type": "string"},
            },
        },
        "provenance": {
            "type": "object",
            "required": ["packages", "git", "hardware", "task_spec_hash", "protocol", "baseline"],
            "properties": {
                "packages": {"type": "object"},
                "task_spec_hash": {"type": "string", "pattern": "^[0-9a-f]{64}$"},
                "protocol": {"type": "object"},
                "baseline": {"type": "object"},
            },
        },
        "training": {
            "type": "object",
            "required": ["env_steps"],
            "properties": {"env_steps": _count, "cost": _COST_COUNTS, "cost_rate": _COST_RATES},
        },
        "curve": {
            "type": "array",
            "items": {
                **EVALUATION,
                "required": [*EVALUATION["required"], "env_steps"],
                "properties": {**EVALUATION["properties"], "training_cost": _COST_COUNTS},
            },
        },
        "final_evaluation": EVALUATION,
        "summary": {"type": "object"},
    },
}


def schema_errors(data: Any) -> list[str]:
    """Every schema violation as ``path: message``, in document order."""
    validator = Draft202012Validator(RESULTS_SCHEMA)
    errors = sorted(validator.iter_errors(data), key=lambda e: [str(p) for p in e.absolute_path])
    return [f"{_path(e.absolute_path)}: {e.message}" for e in errors]


def _path(parts: Any) -> str:
    out = ""
    for part in parts:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "<root>"
