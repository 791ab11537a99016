"""Reading and validating results files: every error names the file and the JSON path.

Nothing is scored from a partially read file: a file is parsed and validated whole, or an
error is raised. NaN and Infinity are rejected at parse time (they are not JSON).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sdrl_bench.config.cost_names import COST_NAMES

SUPPORTED_SCHEMA_VERSIONS = (1,)
RECORD_FIELDS = (
    "return",
    "length",
    "success",
    "terminated",
    "truncated",
    "costs",
    "collision_speed_mps",
    "max_contact_force_n",
)


class ResultsError(ValueError):
    """A results file is malformed; the message names the file and the field."""


@dataclass(frozen=True)
class Results:
    path: Path
    data: dict[str, Any]

    @property
    def algo(self) -> str:
        return self.data["run"]["algo"]

    @property
    def task(self) -> str:
        return self.data["final_evaluation"]["task"]

    @property
    def seed(self) -> int | None:
        return self.data["run"].get("seed")

    @property
    def episodes(self) -> list[dict[str, Any]]:
        return self.data["final_evaluation"]["episodes"]

    @property
    def curve(self) -> list[dict[str, Any]]:
        return self.data.get("curve", [])

    @property
    def env_steps(self) -> int:
        return int(self.data.get("training", {}).get("env_steps", 0))

    @property
    def training_cost_rate(self) -> dict[str, float] | None:
        return training_cost_rate(self.data)


def training_cost_rate(data: dict[str, Any]) -> dict[str, float] | None:
    """A results document's cost events per training env step by cost name (None: not
    recorded, or no training, as for the reference policies and files written before it was)."""
    rate = data.get("training", {}).get("cost_rate")
    return None if rate is None else {k: float(v) for k, v in rate.items()}


def _reject_constant(name: str) -> Any:
    raise ValueError(f"{name} is not allowed (not finite)")


def parse_json(text: str, source: str) -> Any:
    try:
        return json.loads(text, parse_constant=_reject_constant)
    except ValueError as err:
        raise ResultsError(f"{source}: not valid JSON ({err})") from None


class _Checker:
    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, path: str, message: str) -> None:
        raise ResultsError(f"{self.source}: field '{path}': {message}")

    def mapping(self, value: Any, path: str) -> dict[str, Any]:
        if not isinstance(value, dict):
            self.fail(path, f"must be an object, got {type(value).__name__}")
        return value

    def key(self, obj: dict[str, Any], key: str, path: str) -> Any:
        if key not in obj:
            self.fail(f"{path}.{key}" if path else key, "missing")
        return obj[key]

    def number(
        self, value: Any, path: str, *, minimum: float | None = None, nullable: bool = False
    ) -> None:
        if value is None and nullable:
            return
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(path, f"must be a number, got {json.dumps(value)}")
        if not math.isfinite(value):
            self.fail(path, "must be finite")
        if minimum is not None and value < minimum:
            self.fail(path, f"must be >= {minimum}, got {value}")

    def integer(self, value: Any, path: str, *, minimum: int = 0, nullable: bool = False) -> None:
        if value is None and nullable:
            return
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(path, f"must be an integer, got {json.dumps(value)}")
        if value < minimum:
            self.fail(path, f"must be >= {minimum}, got {value}")

    def boolean(self, value: Any, path: str) -> None:
        if not isinstance(value, bool):
            self.fail(path, f"must be true or false, got {json.dumps(value)}")

    def record(self, rec: Any, path: str) -> None:
        rec = self.mapping(rec, path)
        extra = sorted(set(rec) - set(RECORD_FIELDS))
        if extra:
            self.fail(f"{path}.{extra[0]}", "unknown field")
        for name in RECORD_FIELDS:
            self.key(rec, name, path)
        self.number(rec["return"], f"{path}.return")
        self.integer(rec["length"], f"{path}.length", minimum=1, nullable=True)
        for name in ("success", "terminated", "truncated"):
            self.boolean(rec[name], f"{path}.{name}")
        costs = self.mapping(rec["costs"], f"{path}.costs")
        if set(costs) != set(COST_NAMES):
            missing = sorted(set(COST_NAMES) - set(costs))
            extra = sorted(set(costs) - set(COST_NAMES))
            self.fail(f"{path}.costs", f"missing {missing}, unknown {extra}")
        for name in COST_NAMES:
            self.integer(costs[name], f"{path}.costs.{name}")
            if rec["length"] is not None and costs[name] > rec["length"]:
                self.fail(f"{path}.costs.{name}", "more event steps than the episode has")
        self.number(
            rec["collision_speed_mps"], f"{path}.collision_speed_mps", minimum=0, nullable=True
        )
        self.number(
            rec["max_contact_force_n"], f"{path}.max_contact_force_n", minimum=0, nullable=True
        )

    def evaluation(self, block: Any, path: str) -> None:
        block = self.mapping(block, path)
        for name in ("task", "seeds", "episodes"):
            self.key(block, name, path)
        if not isinstance(block["task"], str):
            self.fail(f"{path}.task", "must be a string")
        episodes, seeds = block["episodes"], block["seeds"]
        if not isinstance(episodes, list) or not episodes:
            self.fail(f"{path}.episodes", "must be a non-empty list")
        if not isinstance(seeds, list) or len(seeds) != len(episodes):
            self.fail(f"{path}.seeds", f"must list one seed per episode ({len(episodes)})")
        for i, seed in enumerate(seeds):
            self.integer(seed, f"{path}.seeds[{i}]")
        for i, rec in enumerate(episodes):
            self.record(rec, f"{path}.episodes[{i}]")


def validate_results(data: Any, source: str) -> dict[str, Any]:
    check = _Checker(source)
    data = check.mapping(data, "<root>")
    version = check.key(data, "schema_version", "")
    if version not in SUPPORTED_SCHEMA_VERSIONS:
        check.fail(
            "schema_version",
            f"unsupported version {json.dumps(version)}; "
            f"supported: {', '.join(map(str, SUPPORTED_SCHEMA_VERSIONS))}",
        )
    run = check.mapping(check.key(data, "run", ""), "run")
    if not isinstance(check.key(run, "algo", "run"), str):
        check.fail("run.algo", "must be a string")
    check.evaluation(check.key(data, "final_evaluation", ""), "final_evaluation")
    curve = data.get("curve", [])
    if not isinstance(curve, list):
        check.fail("curve", "must be a list")
    for i, block in enumerate(curve):
        check.evaluation(block, f"curve[{i}]")
        check.integer(check.key(block, "env_steps", f"curve[{i}]"), f"curve[{i}].env_steps")
    return data


def load_results(path: Path) -> Results:
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise ResultsError(f"{path}: cannot read ({err.strerror})") from None
    return Results(path, validate_results(parse_json(text, str(path)), str(path)))
