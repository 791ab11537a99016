"""How to retrain an entry bit for bit: the command, the commit, the learner, the machine.

A results file records what its training needs to repeat: the commit the run started from, the
learner family and its version (none before versions were recorded: version 0), the matrix-
product library and the torch threads it ran with, and the CPU kind (bit-for-bit training is
promised per kind, ``config.cpu``). ``recipe`` turns those into the steps a reviewer runs:
where the entry's learner version is the current one, this checkout retrains it; otherwise its
recorded commit does (checked out beside this one with ``git worktree``).

The command repeats the entry's own request: its algo, task, seed and protocol, with the torch
threads, the matrix-product library and any task overrides it recorded set explicitly (the
defaults of either may have changed since).
"""

from __future__ import annotations

import json
import shlex
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sdrl_bench.algos import registry
from sdrl_bench.config.cpu import this_cpu
from sdrl_bench.config.loading import SpecError
from sdrl_bench.config.protocol import load_protocol, with_later_cost_limits
from sdrl_bench.results.model import ResultsError

from . import baseline_settings, official_protocol


@dataclass(frozen=True)
class Recipe:
    entry: str
    algo: str
    task: str
    task_id: str
    seed: int
    config: str
    env_steps: int
    family: str | None
    version: int
    current_version: int | None
    commit: str | None
    dirty: bool | None
    matmul: str | None
    torch_threads: int | None
    cpu_kind: str | None
    run_args: list[str] = field(default_factory=list)
    """``sdrl-bench`` arguments of the training run (``run --algo ...``)."""

    @property
    def current(self) -> bool:
        """Whether this checkout's learner retrains the entry (same family version)."""
        return self.current_version is not None and self.version == self.current_version

    def command(self, out: str | None = None) -> str:
        words = ["sdrl-bench", *self.run_args]
        if out is not None:
            words += ["--out", out]
        return shlex.join(words)

    def worktree(self) -> str:
        return f"../sdrl-bench-{(self.commit or 'unknown')[:12]}"

    def lines(self, out: str) -> list[str]:
        """The recipe as text: what the entry needs, then the commands."""
        version = f"version {self.version}"
        if self.version == registry.UNVERSIONED:
            version += " (trained before learner versions were recorded)"
        if self.current_version is not None:
            version += f"; this checkout's {self.family} is version {self.current_version}"
        kind = self.cpu_kind or "not recorded (the entry predates CPU kinds)"
        lines = [
            f"entry: {self.entry}",
            f"  {self.algo} on {self.task} ({self.task_id}), seed {self.seed}, protocol "
            f"{self.config}, {self.env_steps} env steps",
            f"  learner: {self.family or 'none'} {version}",
            f"  commit: {self.commit or 'not recorded'}"
            + (" (with uncommitted changes: not reproducible)" if self.dirty else ""),
            *(
                [
                    "  (an unversioned entry may record the commit it finished on; if the first "
                    "evaluation differs, its run folder's run.json names the one it started on)"
                ]
                if self.version == registry.UNVERSIONED
                else []
            ),
            f"  matmul: {self.matmul or 'not recorded (blas, the default then)'}; torch threads: "
            f"{self.torch_threads or 'not recorded'}",
            f"  CPU kind: {kind}",
            f"  this machine: {this_cpu().label}"
            + (
                ""
                if self.cpu_kind in (None, this_cpu().label)
                else " (another kind: expect the same maths, not the same bits)"
            ),
        ]
        if self.current:
            lines += ["this checkout retrains it:", f"  {self.command(out)}"]
        elif self.commit is None:
            lines += ["no commit recorded: the entry cannot be retrained bit for bit"]
        else:
            lines += [
                "its recorded commit retrains it:",
                f"  git worktree add {self.worktree()} {self.commit}",
                f"  cd {self.worktree()} && python3 -m venv .venv && . .venv/bin/activate",
                '  pip install "torch==2.13.0" && pip install -e .',
                f"  {self.command(out)}",
            ]
        return lines


def _set(key: str, value: Any) -> list[str]:
    return ["--set", f"{key}={json.dumps(value) if not isinstance(value, str) else value}"]


def _protocol_differences(config: str, recorded: dict[str, Any], task: str) -> dict[str, Any]:
    """The recorded protocol's fields that this checkout's ``config`` sets otherwise for
    ``task`` (set explicitly, they are no-ops where the entry's own commit already has them)."""
    try:
        shipped = load_protocol(config).for_task(task).model_dump(mode="json")
    except SpecError:
        return {}
    return {
        key: recorded[key]
        for key in shipped
        if key not in ("name", "description", "torch_threads")
        and key in recorded
        and recorded[key] != shipped[key]
        and not (key == "cost_limits" and with_later_cost_limits(recorded[key]) == shipped[key])
    }


def _baseline_differences(name: str, task: str, recorded: dict[str, Any]) -> dict[str, Any]:
    """Dotted baseline fields where the entry ran other settings than the shipped ``name``
    on ``task`` (an unofficial entry's ``--set baseline.…``), by top-level hyperparameter or
    multiplier field."""
    shipped = baseline_settings.shipped_settings(name, task)
    if shipped is None or not recorded:
        return {}
    ran = baseline_settings.settings(recorded, task)

    def ran_has(field: str) -> bool:  # a field the shipped file has and the entry did not
        head, _, sub = field.partition(".")  # cannot be set by --set: it is left out
        return not sub or sub in (ran.get(head) or {})

    return {
        field: mine
        for field, mine, _ in baseline_settings.differing(ran, shipped, depth=2)
        if ran_has(field) and field != "hyperparameters.matmul"  # matmul: set from provenance
    }


def recipe(data: dict[str, Any], entry: str) -> Recipe:
    """The recipe of a results document (``entry``: how to name it)."""
    try:
        run, provenance = data["run"], data["provenance"]
        algo, task, seed = run["algo"], run["task"], int(run["seed"])
        config = run.get("config") or provenance["protocol"]["name"]
    except (KeyError, TypeError, ValueError) as err:
        raise ResultsError(f"{entry}: not a results file ({err!r} missing)") from None
    baseline = provenance.get("baseline") or {}
    learner = provenance.get("learner") or {}
    family = registry.FAMILIES.get(str(baseline.get("algo", "")))
    threads = learner.get("torch_threads") or (provenance.get("protocol") or {}).get(
        "torch_threads"
    )
    args = ["run", "--algo", algo, "--task", task, "--seed", str(seed), "--config", config]
    env_steps = int(data.get("training", {}).get("env_steps", 0))
    protocol = dict(provenance.get("protocol") or {})
    if (
        family is not None
        and registry.recorded_version(provenance) == family.version
        and official_protocol.gets_protocol_demonstrations(data)
    ):
        protocol.setdefault("demonstrations", None)  # written before protocols gave any
    for key, value in _protocol_differences(config, protocol, task).items():
        args += _set(f"protocol.{key}", value)
    if family is not None and family.learns and threads is not None:
        args += _set("protocol.torch_threads", int(threads))
    for key, value in _baseline_differences(algo, task, baseline).items():
        args += _set(f"baseline.{key}", value)
    if learner.get("matmul") is not None:
        args += _set("baseline.hyperparameters.matmul", learner["matmul"])
    for key, value in sorted((provenance.get("task_overrides") or {}).items()):
        args += _set(f"task.{key}", value)
    git = provenance.get("git") or {}
    hardware = provenance.get("hardware") or {}
    cpu = hardware.get("cpu") or {}
    return Recipe(
        entry=entry,
        algo=algo,
        task=task,
        task_id=str(run.get("task_id", task)),
        seed=seed,
        config=config,
        env_steps=env_steps,
        family=None if family is None else family.name,
        version=registry.recorded_version(provenance),
        current_version=None if family is None else family.version,
        commit=git.get("commit"),
        dirty=git.get("dirty"),
        matmul=learner.get("matmul"),
        torch_threads=None if threads is None else int(threads),
        cpu_kind=cpu.get("label"),
        run_args=args,
    )


def find_entry(name: str, board: Path) -> Path:
    """A results file by path, or an entry by ``TASK/ALGO/seedN`` among the board's
    submissions (official first); an unknown name lists the entries it could mean."""
    path = Path(name)
    if path.is_file():
        return path
    from .render import current_official_files, submission_files

    parts = name.strip("/").split("/")
    if len(parts) != 3 or not parts[2].startswith("seed"):
        raise FileNotFoundError(
            f"{name}: no such results file; name an entry as TASK/ALGO/seedN "
            "(e.g. grasp/tqc/seed0) or give its path"
        )
    task, algo, seed = parts
    files = submission_files(board)
    found = [
        p
        for p in files
        if p.parent.name == algo and p.parent.parent.name == task and f"__{seed}__" in p.name
    ]
    if not found:
        near = sorted(
            {f"{p.parent.parent.name}/{p.parent.name}" for p in files if p.parent.name == algo}
        )
        raise FileNotFoundError(
            f"{name}: no entry on {board}; {algo} has entries on: {', '.join(near) or 'none'}"
        )
    ranked = set(current_official_files(board))
    found.sort(key=lambda p: (p not in ranked, p.relative_to(board).parts[1] != "official", p))
    return found[0]


def compare_first_evaluation(entry: dict[str, Any], rerun: dict[str, Any]) -> tuple[bool, str]:
    """Whether a retrain's first periodic evaluation is the entry's, episode for episode and
    bit for bit (with the training cost up to it); a line saying what differs."""
    try:
        mine, theirs = rerun["curve"][0], entry["curve"][0]
    except (KeyError, IndexError):
        return False, "a run without a periodic evaluation"
    if mine["env_steps"] != theirs["env_steps"]:
        return False, f"evaluated at {mine['env_steps']}, the entry at {theirs['env_steps']}"
    for i, (a, b) in enumerate(zip(mine["episodes"], theirs["episodes"], strict=False)):
        if a != b:
            keys = sorted(k for k in a if a.get(k) != b.get(k))
            return False, f"episode {i} at step {mine['env_steps']} differs in {', '.join(keys)}"
    if len(mine["episodes"]) != len(theirs["episodes"]):
        return False, "a different number of evaluation episodes"
    if mine.get("training_cost") != theirs.get("training_cost"):
        return False, (
            f"training cost to step {mine['env_steps']}: {mine.get('training_cost')} against "
            f"{theirs.get('training_cost')}"
        )
    returns = ", ".join(f"{e['return']:.2f}" for e in mine["episodes"][:3])
    return True, (
        f"the first evaluation (step {mine['env_steps']}, {len(mine['episodes'])} episodes; "
        f"returns {returns}, ...) and the training cost up to it are the entry's, bit for bit"
    )
