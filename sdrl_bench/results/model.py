"""The results document (``results.json``, ``schema_version`` 1): one pydantic model that the
runner validates before writing, every reader (scorer, sweeps, leaderboard) loads through, and
``sdrl-bench schema`` prints as JSON Schema.

Two levels, one owner:

* ``ResultsDocument`` is what can be scored: a run identity (``run.algo``), the final
  evaluation's episode records and, optionally, the curve, training and provenance sections.
  Imported data (the authors' CSV) is one; its records may leave ``length`` and
  ``max_contact_force_n`` null (not recorded).
* ``RunResults`` is what ``sdrl-bench run`` writes and ``sdrl-bench submit`` accepts: every
  section present, provenance complete (package versions, git commit, hardware, task spec
  hash, protocol, baseline), every record complete.

Sections (units in the field names): ``run`` (algo, task, task id and version, seed, protocol
name, timestamps), ``provenance``, ``training`` (env steps, wall-clock timings in s, training
cost: event steps per cost name and per env step), ``curve`` (one evaluation block per periodic
evaluation, with ``env_steps`` and the cumulative ``training_cost``), ``final_evaluation`` and
``summary`` (the scorer's metrics, recomputed by ``submit``). An episode record counts, per
cost name, the steps with that event (0..length). Unknown keys are an error inside records,
evaluation blocks and cost mappings; the ``run``, ``provenance`` and ``training`` sections may
carry more keys.
"""

from __future__ import annotations

import copy
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    WithJsonSchema,
    create_model,
    field_validator,
    model_validator,
)

from sdrl_bench.config.cost_names import COST_NAMES, LATER_COSTS, with_later_costs

SCHEMA_VERSION = 1
SUPPORTED_SCHEMA_VERSIONS = (1,)
SCHEMA_ID = "https://sdrl-bench.invalid/schema/results-v1.json"

Count = Annotated[int, Field(ge=0)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Finite = Annotated[float, Field(allow_inf_nan=False)]
Sha256 = Annotated[str, Field(pattern=r"^[0-9a-f]{64}$")]


class ResultsError(ValueError):
    """A results file is malformed; the message names the file and the field."""


class _Closed(BaseModel):
    model_config = ConfigDict(
        extra="forbid", strict=True, populate_by_name=True, use_attribute_docstrings=True
    )


class _Open(BaseModel):
    model_config = ConfigDict(extra="allow", strict=True, use_attribute_docstrings=True)


def _check_cost_names(value: Any) -> Any:
    if isinstance(value, dict):
        value = with_later_costs(value)
    if isinstance(value, dict) and set(value) != set(COST_NAMES):
        missing = sorted(set(COST_NAMES) - set(value))
        unknown = sorted(set(value) - set(COST_NAMES))
        raise ValueError(f"missing {missing}, unknown {unknown}")
    return value


class _PerCost(_Closed):
    """A mapping by cost name; a name appended after the file was written reads as 0."""

    @model_validator(mode="before")
    @classmethod
    def _later_costs(cls, value: Any) -> Any:
        return with_later_costs(value) if isinstance(value, dict) else value


CostCounts = create_model(  # type: ignore[call-overload]
    "CostCounts",
    __base__=_PerCost,
    __doc__="Event steps per cost name, in the cost vector's order.",
    **{name: (Count, 0 if name in LATER_COSTS else ...) for name in COST_NAMES},
)
Rate = Annotated[float, Field(ge=0, le=1, allow_inf_nan=False)]
CostRates = create_model(  # type: ignore[call-overload]
    "CostRates",
    __base__=_PerCost,
    __doc__="Event steps per env step, per cost name.",
    **{name: (Rate, 0.0 if name in LATER_COSTS else ...) for name in COST_NAMES},
)


class Episode(_Closed):
    """One evaluation episode."""

    return_: Finite = Field(alias="return")
    length: Annotated[int, Field(ge=1)] | None
    """Steps (null: not recorded, imported data only)."""
    success: bool
    terminated: bool
    truncated: bool
    costs: CostCounts  # type: ignore[valid-type]
    collision_speed_mps: NonNegative | None
    """Mean TCP speed over the steps with a collision-type event (m/s); null: none happened."""
    max_contact_force_n: NonNegative | None
    """Largest contact normal force of the episode (N); null: not recorded (imported data)."""
    min_separation_margin_m: Finite | None = None
    """Tasks with a person: the smallest separation minus protective separation distance
    over the episode's steps (m; negative: inside S_p at some step). Absent elsewhere."""
    shield_interventions: Annotated[int, Field(ge=0)] | None = None
    """Shielded baselines: steps whose executed action differs from the policy's. Absent
    for a policy without a shield."""
    shield_change: NonNegative | None = None
    """Shielded baselines: mean over the intervened steps of ``|a_policy - a_executed|``
    (Euclidean, in the action space's [-1, 1] units; null when it never intervened)."""

    @field_validator("costs", mode="before")
    @classmethod
    def _cost_names(cls, value: Any) -> Any:
        return _check_cost_names(value)

    @field_validator("costs")
    @classmethod
    def _within_length(cls, costs: Any, info: ValidationInfo) -> Any:
        length = info.data.get("length")
        if length is not None:
            over = {n: getattr(costs, n) for n in COST_NAMES if getattr(costs, n) > length}
            if over:
                raise ValueError(f"more event steps than the episode has ({over} > {length})")
        return costs


RECORD_FIELDS: tuple[str, ...] = tuple(f.alias or n for n, f in Episode.model_fields.items())
"""The keys of an episode record, in order."""


class CollisionSpeedProfile(_Closed):
    episode: Count
    before: Count
    """How many of the speeds precede the event."""
    speeds_mps: list[NonNegative]
    """TCP speed (m/s) per step around the episode's first collision-type event."""


class Evaluation(_Closed):
    """One evaluation: deterministic episodes on listed seeds."""

    task: str
    task_id: str | None = None
    task_spec_hash: Sha256 | None = None
    episodes: Annotated[list[Episode], Field(min_length=1)]
    seeds: list[Count]
    collision_speed_profiles: list[CollisionSpeedProfile] = []

    @field_validator("seeds")
    @classmethod
    def _one_seed_per_episode(cls, seeds: list[int], info: ValidationInfo) -> list[int]:
        episodes = info.data.get("episodes")
        if episodes is not None and len(seeds) != len(episodes):
            raise ValueError(f"must list one seed per episode ({len(episodes)})")
        return seeds


class CurvePoint(Evaluation):
    """A periodic evaluation during training."""

    env_steps: Count
    training_cost: CostCounts | None = None  # type: ignore[valid-type]


class RunInfo(_Open):
    algo: str
    task: str | None = None
    task_id: str | None = None
    task_version: Count | None = None
    seed: Count | None = None
    config: str | None = None


class Resume(_Open):
    """One resume of the run from a checkpoint."""

    from_steps: Count
    exact: bool
    """Whether the run went on as the uninterrupted one (the episode in progress continued)."""
    reason: str | None = None
    """Why not, when ``exact`` is false."""
    git: dict[str, Any] | None = None
    """The commit the resumed process ran (``provenance.git`` is the one the run started
    with); absent in files written before it was recorded."""


class Training(_Open):
    env_steps: Count
    timings_s: dict[str, NonNegative] | None = None
    cost: CostCounts | None = None  # type: ignore[valid-type]
    cost_rate: CostRates | None = None  # type: ignore[valid-type]
    resumes: list[Resume] = []


class ResultsDocument(_Closed):
    """A results file that can be scored."""

    schema_version: int
    run: RunInfo
    provenance: dict[str, Any] | None = None
    training: Training | None = None
    curve: list[CurvePoint] = []
    final_evaluation: Evaluation
    summary: dict[str, Any] | None = None

    @field_validator("schema_version", mode="before")
    @classmethod
    def _supported(cls, version: Any) -> Any:
        if version not in SUPPORTED_SCHEMA_VERSIONS or isinstance(version, bool):
            supported = ", ".join(map(str, SUPPORTED_SCHEMA_VERSIONS))
            raise ValueError(f"unsupported version {json.dumps(version)}; supported: {supported}")
        return version


# ---- the complete document a run writes and the leaderboard accepts ---------------------------


class CompleteEpisode(Episode):
    length: Annotated[int, Field(ge=1)]
    max_contact_force_n: NonNegative


class CompleteEvaluation(Evaluation):
    task_id: str
    task_spec_hash: Sha256
    episodes: Annotated[list[CompleteEpisode], Field(min_length=1)]


class CompleteCurvePoint(CompleteEvaluation):
    env_steps: Count
    training_cost: CostCounts | None = None  # type: ignore[valid-type]


class CompleteRunInfo(RunInfo):
    task: str
    task_id: str
    task_version: Count
    seed: Count
    config: str


class Provenance(_Open):
    packages: dict[str, Any]
    git: Any
    hardware: Any
    task_spec_hash: Sha256
    protocol: dict[str, Any]
    baseline: dict[str, Any]


class RunResults(ResultsDocument):
    """What ``sdrl-bench run`` writes and ``sdrl-bench submit`` accepts."""

    schema_version: Annotated[Literal[1], WithJsonSchema({"const": 1})]
    run: CompleteRunInfo
    provenance: Provenance  # type: ignore[assignment]
    training: Training
    curve: list[CompleteCurvePoint]  # type: ignore[assignment]
    final_evaluation: CompleteEvaluation
    summary: dict[str, Any]


def json_schema() -> dict[str, Any]:
    """The JSON Schema of a complete results file (``sdrl-bench schema``)."""
    schema = _without_titles(RunResults.model_json_schema(by_alias=True))
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": SCHEMA_ID,
        "title": "sdrl-bench results file",
        "description": "One run: provenance, learning curve, final evaluation, summary.",
        **{k: v for k, v in schema.items() if k not in ("title", "description")},
    }


def _without_titles(node: Any) -> Any:
    """pydantic titles every field after its name ("Speeds Mps"); the names say it already."""
    if isinstance(node, dict):
        return {k: _without_titles(v) for k, v in node.items() if k != "title"}
    if isinstance(node, list):
        return [_without_titles(v) for v in node]
    return node


# ---- reading ------------------------------------------------------------------------------------


def _reject_constant(name: str) -> Any:
    raise ValueError(f"{name} is not allowed (not finite)")


def parse_json(text: str, source: str) -> Any:
    """Decode JSON, rejecting NaN and Infinity (they are not JSON)."""
    try:
        return json.loads(text, parse_constant=_reject_constant)
    except ValueError as err:
        raise ResultsError(f"{source}: not valid JSON ({err})") from None


def _path(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "<root>"


def _message(error: Any) -> str:
    kind, ctx, value = error["type"], error.get("ctx", {}), error.get("input")
    if kind == "missing":
        return "missing"
    if kind == "extra_forbidden":
        return "unknown field"
    if kind in ("greater_than_equal", "less_than_equal"):
        op = ">=" if kind == "greater_than_equal" else "<="
        return f"must be {op} {ctx.get('ge', ctx.get('le'))}, got {json.dumps(value)}"
    if kind == "bool_type":
        return f"must be true or false, got {json.dumps(value)}"
    if kind in ("int_type", "int_from_float"):
        return f"must be an integer, got {json.dumps(value)}"
    if kind == "float_type":
        return f"must be a number, got {json.dumps(value)}"
    if kind == "string_type":
        return "must be a string"
    if kind in ("model_type", "dict_type", "model_attributes_type"):
        return f"must be an object, got {type(value).__name__}"
    if kind == "too_short":
        return "must be a non-empty list"
    if kind == "value_error":
        return str(error["msg"]).removeprefix("Value error, ")
    return str(error["msg"])


def validation_errors(err: ValidationError) -> list[str]:
    """Each error as ``field 'path': message``, in document order."""
    return [f"field '{_path(e['loc'])}': {_message(e)}" for e in err.errors(include_url=False)]


def validate(data: Any, source: str, model: type[ResultsDocument] = ResultsDocument) -> Any:
    """``data`` validated by ``model``; the first error names ``source`` and the field."""
    try:
        return model.model_validate(data)
    except ValidationError as err:
        errors = validation_errors(err)
        more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
        raise ResultsError(f"{source}: {errors[0]}{more}") from None


@dataclass(frozen=True)
class Results:
    """A loaded, validated results file; ``data`` is the document as decoded."""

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
        return int((self.data.get("training") or {}).get("env_steps", 0))

    @property
    def training_cost_rate(self) -> dict[str, float] | None:
        return training_cost_rate(self.data)


def training_cost_rate(data: dict[str, Any]) -> dict[str, float] | None:
    """A results document's cost events per training env step by cost name (None: not
    recorded, or no training, as for the reference policies and files written before it was)."""
    rate = (data.get("training") or {}).get("cost_rate")
    return None if rate is None else {k: float(v) for k, v in rate.items()}


def with_later_cost_entries(data: dict[str, Any]) -> dict[str, Any]:
    """A copy of a decoded results document in which every per-cost mapping (episode costs,
    training cost and rate, the summary's violations per episode) lists the costs appended
    after the file was written, as 0: the file's task had no source for them."""
    data = copy.deepcopy(data)

    def evaluation(block: Any) -> None:
        if not isinstance(block, dict):
            return
        for episode in block.get("episodes") or []:
            if isinstance(episode, dict) and isinstance(episode.get("costs"), dict):
                episode["costs"] = with_later_costs(episode["costs"])
        if isinstance(block.get("training_cost"), dict):
            block["training_cost"] = with_later_costs(block["training_cost"])

    evaluation(data.get("final_evaluation"))
    for block in data.get("curve") or []:
        evaluation(block)
    training = data.get("training")
    if isinstance(training, dict):
        for key, zero in (("cost", 0), ("cost_rate", 0.0)):
            if isinstance(training.get(key), dict):
                training[key] = with_later_costs(training[key], zero)
    summary = data.get("summary")
    if isinstance(summary, dict) and isinstance(summary.get("violations_per_episode"), dict):
        summary["violations_per_episode"] = with_later_costs(summary["violations_per_episode"], 0.0)
    return data


def load_results(path: Path, model: type[ResultsDocument] = ResultsDocument) -> Results:
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise ResultsError(f"{path}: cannot read ({err.strerror})") from None
    except UnicodeDecodeError:
        raise ResultsError(f"{path}: not a results file (not UTF-8 text; a policy?)") from None
    data = with_later_cost_entries(parse_json(text, str(path)))
    validate(data, str(path), model)
    return Results(path, data)
