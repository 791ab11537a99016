"""``sdrl-bench submit``: validate results files and accept them onto the leaderboard.

Checks, in order (the first failure rejects the submission and changes nothing):

1. size (at most ``MAX_BYTES``), then strict JSON (NaN/Infinity rejected);
2. the complete results model (``sdrl_bench.results.model.RunResults``, whose JSON Schema
   ``sdrl-bench schema`` prints): types, ranges, counts within episode lengths, one seed per
   episode; the error names the field by its JSON path;
3. provenance: the task id and version exist, and the task-spec hash equals the official
   spec's hash (a modified task is rejected);
4. integrity: every stored summary number is recomputed from the episode records and must
   match; the curve's env steps increase and end at or before the training budget;
5. no duplicate (same content hash, or same algo/task/task version/baseline settings/shield
   versions/seed/submitter), safe names.

A run whose protocol deviates from the official one (``configs/default.yaml``: budget,
evaluation schedule, eval seeds, episode count, cost limits), or that names a shipped baseline
but ran other settings (``baseline_settings``), is accepted into the separate *unofficial*
table, with the reasons. Accepted files are written atomically under
``submissions/{official,unofficial}/TASK/ALGO/`` and the tables are regenerated in the same
step; a folder of runs is accepted all together or not at all.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sdrl_bench.algos import registry
from sdrl_bench.config.files import atomic_write_bytes, file_sha256
from sdrl_bench.config.protocol import evaluation_seeds
from sdrl_bench.envs.tasks.registry import all_specs
from sdrl_bench.leaderboard import baseline_settings
from sdrl_bench.results.files import results_files
from sdrl_bench.results.model import (
    ResultsError,
    RunResults,
    parse_json,
    validate,
    with_later_cost_entries,
)
from sdrl_bench.run.layout import checkpoint_steps
from sdrl_bench.scoring.metrics import json_summary, score_episodes

from . import official_protocol, robustness
from .render import has_person, submission_files

MAX_BYTES = 20 * 1024 * 1024
SAFE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")


class SubmissionError(ValueError):
    """A rejected submission; the message names the file and what is wrong."""


@dataclass
class Verdict:
    source: Path
    data: dict[str, Any]
    raw: bytes
    content_hash: str
    submitter: str
    official: bool
    reasons: list[str] = field(default_factory=list)
    robustness_row: str | None = None
    """The suite row of a robustness entry (``submit --robustness``); None: a ranked entry."""

    @property
    def destination(self) -> Path:
        run = self.data["run"]
        if self.robustness_row is not None:
            return robustness.destination(self.data, self.submitter, self.content_hash)
        table = "official" if self.official else "unofficial"
        name = f"{self.submitter}__seed{run['seed']}__{self.content_hash[:12]}.json"
        return Path("submissions") / table / run["task"] / run["algo"] / name

    @property
    def identity(self) -> tuple[str, ...]:
        return _identity(self.data, self.submitter, self.robustness_row or "")


def content_hash(data: Any) -> str:
    canonical = json.dumps(data, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(canonical.encode()).hexdigest()


def _same(stored: Any, computed: Any) -> bool:
    if isinstance(computed, dict):
        return (
            isinstance(stored, dict)
            and stored.keys() == computed.keys()
            and all(_same(stored[k], computed[k]) for k in computed)
        )
    if (
        isinstance(computed, float)
        and isinstance(stored, (int, float))
        and not isinstance(stored, bool)
    ):
        return math.isclose(stored, computed, rel_tol=1e-9, abs_tol=1e-12)
    return stored == computed


def check_file(path: Path, submitter: str, robustness_entry: bool = False) -> Verdict:
    """The verdict on one results file; with ``robustness_entry`` it must be a row of
    ``sdrl-bench robustness`` under the official protocol (``leaderboard.robustness``)."""
    path = Path(path)
    where = str(path)
    if not SAFE_NAME.match(submitter):
        raise SubmissionError(
            f"submitter name {submitter!r} is not allowed: use 1-64 letters, "
            "digits, '_', '-' or '.', starting with a letter or digit"
        )
    size = path.stat().st_size
    if size > MAX_BYTES:
        raise SubmissionError(f"{where}: {size} bytes is over the {MAX_BYTES}-byte limit")
    raw = path.read_bytes()
    try:
        data = parse_json(raw.decode("utf-8"), where)
    except UnicodeDecodeError:
        raise SubmissionError(f"{where}: not UTF-8 text") from None
    except ResultsError as err:
        raise SubmissionError(str(err)) from None
    hashed = data
    data = with_later_cost_entries(data)
    try:
        validate(data, where, RunResults)
    except ResultsError as err:
        raise SubmissionError(str(err)) from None
    run = data["run"]
    for key in ("algo", "task"):
        if not SAFE_NAME.match(run[key]):
            raise SubmissionError(f"{where}: field 'run.{key}': unsafe name {run[key]!r}")
    row = None
    if robustness_entry:
        try:
            row = robustness.check_entry(data, where)
        except robustness.RobustnessEntryError as err:
            raise SubmissionError(str(err)) from None
    else:
        _check_task(data, where)
    _check_integrity(data, where)
    reasons = official_protocol.deviations(data) + baseline_settings.deviations(data)
    if row is not None and reasons:
        raise SubmissionError(
            f"{where}: a robustness entry needs the official protocol and baseline settings; "
            f"it has {reasons[0]}"
        )
    return Verdict(path, data, raw, content_hash(hashed), submitter, not reasons, reasons, row)


def _check_task(data: dict[str, Any], where: str) -> None:
    run = data["run"]
    specs = {s.id: s for s in all_specs().values()}
    spec = specs.get(run["task_id"])
    if spec is None or spec.name != run["task"]:
        raise SubmissionError(
            f"{where}: field 'run.task_id': unknown task {run['task_id']!r} "
            f"for {run['task']!r}; valid: {', '.join(sorted(specs))}"
        )
    if run["task_version"] != spec.version:
        raise SubmissionError(
            f"{where}: field 'run.task_version': {run['task_version']} is not "
            f"the current version {spec.version} of {spec.id}"
        )
    for key, value in (
        ("provenance.task_spec_hash", data["provenance"]["task_spec_hash"]),
        ("final_evaluation.task_spec_hash", data["final_evaluation"]["task_spec_hash"]),
    ):
        if value != spec.spec_hash:
            raise SubmissionError(
                f"{where}: field '{key}': {value[:12]}… differs from the "
                f"official {spec.id} spec ({spec.spec_hash[:12]}…): the task "
                "was modified"
            )
    if data["final_evaluation"]["task"] != run["task"]:
        raise SubmissionError(f"{where}: field 'final_evaluation.task' differs from 'run.task'")


def _check_integrity(data: dict[str, Any], where: str) -> None:
    computed = json_summary(score_episodes(data["final_evaluation"]["episodes"]))
    stored = data["summary"]
    for key, value in computed.items():
        if key not in stored:
            raise SubmissionError(f"{where}: field 'summary.{key}': missing")
        if not _same(stored[key], value):
            raise SubmissionError(
                f"{where}: field 'summary.{key}': stored "
                f"{json.dumps(stored[key])}, the episode records give "
                f"{json.dumps(value)}"
            )
    steps = [block["env_steps"] for block in data["curve"]]
    if steps != sorted(set(steps)):
        raise SubmissionError(f"{where}: field 'curve': env_steps must strictly increase")
    if steps and steps[-1] > data["training"]["env_steps"]:
        raise SubmissionError(
            f"{where}: field 'training.env_steps': smaller than the curve's "
            f"last evaluation ({steps[-1]})"
        )
    _check_derived(data, where)


def _check_derived(data: dict[str, Any], where: str) -> None:
    """Every figure that follows from the run's own protocol must be what it implies: the
    budget, the evaluation grid and seeds, the training cost rate (a hand-edited
    ``training.env_steps`` or a trimmed curve is rejected, not ranked)."""
    protocol = data["provenance"]["protocol"]
    training, curve = data["training"], data["curve"]
    steps = [block["env_steps"] for block in curve]

    def fail(field: str, message: str) -> None:
        raise SubmissionError(f"{where}: field '{field}': {message}")

    baseline = data["provenance"]["baseline"]
    checkpoint = data["run"].get("checkpoint")
    if checkpoint is not None and not curve:
        # ``sdrl-bench eval`` of a saved policy: its steps are those of the checkpoint it loaded.
        try:
            steps_of_checkpoint = checkpoint_steps(checkpoint)
        except ValueError:
            steps_of_checkpoint = None
        if steps_of_checkpoint != training["env_steps"]:
            fail("training.env_steps", f"{training['env_steps']} is not the step of {checkpoint}")
    elif registry.learns(baseline.get("algo")):
        total, every = protocol.get("total_env_steps"), protocol.get("eval_every_steps")
        if not isinstance(total, int) or not isinstance(every, int) or every <= 0:
            fail("provenance.protocol", "needs integer total_env_steps and eval_every_steps")
        chunk = registry.family(baseline["algo"]).collection_steps(
            baseline.get("hyperparameters") or {}
        )
        grid = [*range(every, total, every), total]
        if len(steps) != len(grid) or not all(
            g <= s < g + chunk for g, s in zip(grid, steps, strict=False)
        ):
            fail("curve", f"evaluations at {steps}; the protocol evaluates at {grid}")
        if training["env_steps"] != steps[-1]:
            fail(
                "training.env_steps",
                f"{training['env_steps']}, but the run's protocol ({total} env steps) and its "
                f"last evaluation give {steps[-1]}",
            )
        seeds = evaluation_seeds(protocol["eval_seed_base"], protocol["eval_episodes"])
        for i, block in enumerate(curve):
            if block["seeds"] != seeds:
                fail(f"curve[{i}].seeds", "not the protocol's evaluation seeds")
    else:
        if training["env_steps"] != 0 or curve:
            fail("training.env_steps", "a reference policy does not train (0 steps, no curve)")
    final = data["final_evaluation"]["seeds"]
    if final != evaluation_seeds(protocol["eval_seed_base"], len(final)):
        fail("final_evaluation.seeds", "not the protocol's evaluation seeds")
    cost, rate = training.get("cost"), training.get("cost_rate")
    if cost is not None and rate is not None:
        for name, count in cost.items():
            expected = count / training["env_steps"] if training["env_steps"] else 0.0
            if not _same(rate[name], expected):
                fail(f"training.cost_rate.{name}", f"{rate[name]}, training.cost gives {expected}")
    if curve and cost is not None and curve[-1].get("training_cost") not in (None, cost):
        fail("curve[-1].training_cost", "differs from training.cost at the same step")


def _identity(data: dict[str, Any], submitter: str, row: str) -> tuple[str, ...]:
    """One entry per (algo, task, task version, baseline settings, shield versions, training
    budget, protocol demonstrations, seed, submitter, robustness row or ""): a run on a bumped
    task version, with changed baseline settings, behind a bumped shield, on a raised budget
    or with the demonstrations a protocol now gives is a new entry, not a duplicate of the
    archived one."""
    run = data["run"]
    version = str(int(run.get("task_version", 0)))
    settings = baseline_settings.digest(data)
    shields = " ".join(
        f"{name}-v{v}"
        for name, v in baseline_settings.shield_versions(data, has_person(run["task"]))
    )
    learns = registry.learns(data["provenance"]["baseline"].get("algo"))
    budget = str(data["training"]["env_steps"]) if learns else ""
    demos = (
        json.dumps(data["provenance"]["protocol"].get("demonstrations"), sort_keys=True)
        if official_protocol.gets_protocol_demonstrations(data)
        else ""
    )
    seed = str(run["seed"])
    return (
        run["algo"],
        run["task"],
        version,
        settings,
        shields,
        budget,
        demos,
        seed,
        submitter,
        row,
    )


def _existing(board: Path) -> tuple[set[str], set[tuple[str, ...]]]:
    hashes, identities = set(), set()
    robustness_folder = board / "submissions" / robustness.FOLDER
    for path in submission_files(board, robustness_entries=True):
        data = json.loads(path.read_text())
        hashes.add(content_hash(data))
        row = robustness.row_key(data) if robustness_folder in path.parents else ""
        identities.add(_identity(data, path.name.split("__")[0], row))
    return hashes, identities


def _expand(source: Path) -> list[Path]:
    try:
        return results_files([source], "*.json")
    except FileNotFoundError as err:
        raise SubmissionError(str(err)) from None


def submit(
    source: Path,
    board: Path,
    submitter: str,
    robustness_entries: bool = False,
    dry_run: bool = False,
) -> list[Verdict]:
    """Validate every file first; accept all of them, or none (raising the first error).
    ``robustness_entries``: the files are rows of ``sdrl-bench robustness``; ``dry_run``:
    validate and return the verdicts, write nothing. A ``board`` folder that does not exist
    yet is started (the CLI asks for ``--new-board`` first)."""
    from .render import write_tables

    board = Path(board)
    hashes, identities = _existing(board)
    verdicts = []
    for path in _expand(Path(source)):
        verdict = check_file(path, submitter, robustness_entries)
        if verdict.content_hash in hashes:
            raise SubmissionError(f"{path}: duplicate: this exact result is already on the board")
        if verdict.identity in identities:
            algo, task, version, settings, shields, budget, _, seed, who, row = verdict.identity
            raise SubmissionError(
                f"{path}: duplicate: {who} already submitted {algo} on {task} with seed {seed} "
                f"(task version {version}, baseline settings {settings}"
                f"{', shields ' + shields if shields else ''}"
                f"{', ' + budget + ' env steps' if budget else ''}{', row ' + row if row else ''})"
            )
        hashes.add(verdict.content_hash)
        identities.add(verdict.identity)
        verdicts.append(verdict)
    root = board.resolve()
    for verdict in verdicts:
        target = (board / verdict.destination).resolve()
        if root not in target.parents:
            raise SubmissionError(f"{verdict.source}: destination escapes the leaderboard folder")
    if dry_run:
        return verdicts
    policies = [_policy_files(verdict) for verdict in verdicts]
    for verdict, files in zip(verdicts, policies, strict=True):
        target = board / verdict.destination
        for source, suffix in files:
            atomic_write_bytes(target.with_name(target.stem + suffix), source.read_bytes())
        atomic_write_bytes(target, verdict.raw)
    write_tables(board)
    return verdicts


def _policy_files(verdict: Verdict) -> list[tuple[Path, str]]:
    """The exported policy a results file carries (``RESULTS.onnx`` and its sidecar beside it,
    ``sdrl-bench export``), as (source, destination suffix); it must be the policy the file
    was evaluated with where the file names one (``provenance.policy_sha256``)."""
    from sdrl_bench.run.export import sidecar_path

    policy = verdict.source.with_suffix(".onnx")
    if not policy.is_file():
        return []
    sidecar = sidecar_path(policy)
    if not sidecar.is_file():
        raise SubmissionError(f"{policy}: the exported policy has no sidecar {sidecar.name}")
    expected = verdict.data["provenance"].get("policy_sha256")
    if expected is not None and file_sha256(policy) != expected:
        raise SubmissionError(
            f"{policy} is not the policy {verdict.source.name} was evaluated with (sha256)"
        )
    return [(policy, ".onnx"), (sidecar, ".onnx.json")]
