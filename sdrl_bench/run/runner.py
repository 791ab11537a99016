"""train -> periodic evaluation -> checkpoint -> results JSON, and resume of an interrupted run.

Run folder::

    RUN_DIR/run.json                 resolved request: baseline, protocol, task spec, seed;
                                     each resume (from which step, whether exact)
    RUN_DIR/checkpoints/             see ``checkpoint``
    RUN_DIR/tb/                      TensorBoard logs (SB3 logger)
    RUN_DIR/results.json             written last

Every file is written atomically and a kill at any moment leaves the previous checkpoint usable.
A resumed run continues from the newest checkpoint with its model, replay buffer, multipliers,
RNG states, evaluation history and the training episode in progress, so no evaluation record is
lost or duplicated and the run is the uninterrupted one, bit for bit (``results.json`` lists
the resumes under ``training.resumes``).
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError

from sdrl_bench.algos import demonstrations, registry
from sdrl_bench.algos.callbacks import ConstraintCallback
from sdrl_bench.config.baseline import BaselineSpec, load_baseline, recorded_baseline
from sdrl_bench.config.files import atomic_write_json, read_json
from sdrl_bench.config.loading import SpecError, apply_overrides, lists_to_tuples
from sdrl_bench.config.protocol import Protocol, load_protocol
from sdrl_bench.config.task_spec import with_overrides
from sdrl_bench.envs.factory import baseline_env, shield_record
from sdrl_bench.envs.tasks.registry import all_specs, resolve
from sdrl_bench.run import checkpoint
from sdrl_bench.run.evaluation import evaluate
from sdrl_bench.run.interrupt import RunInterrupted, StopOnSignal
from sdrl_bench.run.layout import (
    checkpoints_dir,
    latest_checkpoint,
)
from sdrl_bench.run.provenance import git_state
from sdrl_bench.run.results_file import evaluation_block, results_document, training_block

Reporter = Callable[[int, dict[str, Any]], None]
log = logging.getLogger(__name__)

CHUNK_STEPS = 64
"""The learner trains in ``learn`` calls of at most this many env steps, and a stop request (a
signal) is honoured between two of them, where no step is half done: the checkpoint it writes
then resumes exactly. A chunk takes about 2 s at the default learner size on this project's
CPU, 13 s at the authors'; an on-policy learner's chunk is its rollout."""


@dataclass(frozen=True)
class RunRequest:
    algo: str
    task: str
    seed: int = 0
    config: str = "default"
    steps: int | None = None
    overrides: dict[str, Any] = field(default_factory=dict)
    """``protocol.<field>``, ``baseline.<field>`` or ``task.<field>`` dotted keys."""


def _split_overrides(overrides: dict[str, Any]) -> dict[str, dict[str, Any]]:
    groups: dict[str, dict[str, Any]] = {"protocol": {}, "baseline": {}, "task": {}}
    for key, value in overrides.items():
        head, _, rest = key.partition(".")
        if head not in groups or not rest:
            raise SpecError(f"override {key!r} must start with protocol., baseline. or task.")
        groups[head][rest] = value
    return groups


def resolve_request(req: RunRequest) -> dict[str, Any]:
    """Everything the run needs, validated before any work starts."""
    groups = _split_overrides(req.overrides)
    baseline = load_baseline(req.algo)
    if groups["baseline"]:
        baseline = apply_overrides(
            baseline, groups["baseline"], "baseline", open_mappings=("hyperparameters",)
        )
    registry.family_of(baseline)  # an unknown learner family fails here, before training
    protocol = task_protocol(load_protocol(req.config), req.task)
    if req.steps is not None:
        if req.steps <= 0:
            raise ValueError(f"--steps must be positive, got {req.steps}")
        groups["protocol"]["total_env_steps"] = req.steps
        groups["protocol"].setdefault("eval_every_steps", min(protocol.eval_every_steps, req.steps))
    if groups["protocol"]:
        protocol = apply_overrides(protocol, groups["protocol"], "run config")
    return _resolved(baseline, protocol, req.task, req.seed, groups["task"])


def task_protocol(protocol: Protocol, task: str) -> Protocol:
    """``protocol`` as a run on ``task`` follows it (``Protocol.for_task``), after checking
    that its per-task budgets and demonstrations name registered tasks (a misspelt one would
    silently apply to nothing)."""
    for table in ("task_env_steps", "task_demonstrations"):
        unknown = sorted(set(getattr(protocol, table)) - set(all_specs()))
        if unknown:
            raise SpecError(
                f"run config {protocol.name!r}: {table} names unknown tasks {unknown}; "
                f"valid tasks: {', '.join(sorted(all_specs()))}"
            )
    return protocol.for_task(resolve(task).name)


def _resolved(
    baseline: BaselineSpec,
    protocol: Protocol,
    task_name: str,
    seed: int,
    task_overrides: dict[str, Any],
) -> dict[str, Any]:
    """What a run needs: the specs, and the task from its registry with its overrides."""
    task = resolve(task_name)
    if task_overrides:
        task = with_overrides(task, task_overrides)
    return {
        "baseline": baseline,
        "protocol": protocol,
        "task": task,
        "seed": seed,
        "task_overrides": task_overrides,
    }


def _recorded_request(run_dir: Path, run_json: dict[str, Any]) -> dict[str, Any]:
    """A started run's request as ``run.json`` recorded it: the baseline and protocol it began
    with (overrides and ``--steps`` applied), not what their files say now, so that editing,
    moving or deleting a baseline file a run was started from (``--algo PATH``) changes
    nothing in the run, its resume or its export. The task comes from its registry and must
    still hash as recorded."""
    req = run_json["request"]
    try:
        baseline = recorded_baseline(run_json["baseline"])
        protocol = Protocol.model_validate(lists_to_tuples(run_json["protocol"]))
    except ValidationError as err:
        raise SpecError(
            f"{run_dir}/run.json: the recorded baseline or protocol no longer validates "
            f"({err.error_count()} errors; first: {err.errors()[0]['loc']}); start a new run"
        ) from None
    registry.family_of(baseline)
    task_overrides = _split_overrides(req["overrides"])["task"]
    return _resolved(baseline, protocol, req["task"], req["seed"], task_overrides)


def _new_run_json(req: RunRequest, resolved: dict[str, Any]) -> dict[str, Any]:
    return {
        "request": {
            "algo": req.algo,
            "task": req.task,
            "seed": req.seed,
            "config": req.config,
            "steps": req.steps,
            "overrides": req.overrides,
        },
        "baseline": resolved["baseline"].model_dump(mode="json"),
        "protocol": resolved["protocol"].model_dump(mode="json"),
        "task_spec": resolved["task"].model_dump(mode="json"),
        "task_spec_hash": resolved["task"].spec_hash,
        "created": datetime.now(UTC).isoformat(),
        "git": git_state(),
    }


def _check_learner(req: RunRequest, resolved: dict[str, Any]) -> None:
    """Build the learner once on a throwaway env, so that hyperparameters it refuses fail
    (one line, naming the field) before the run folder is written."""
    baseline = resolved["baseline"]
    if not registry.family_of(baseline).learns:
        return
    env = baseline_env(req.task, baseline, overrides=resolved["task_overrides"] or None)
    try:
        multipliers = registry.make_multiplier_state(baseline, resolved["protocol"])
        registry.build_learner(baseline, env, req.seed, multipliers)
    finally:
        env.close()


class Run:
    """One training run in its folder. Use ``Run.start`` or ``Run.resume``, then ``execute``."""

    def __init__(
        self,
        run_dir: Path,
        run_json: dict[str, Any],
        reporter: Reporter | None,
        git: dict[str, Any] | None = None,
    ) -> None:
        self.dir = run_dir
        self.meta = run_json
        self.reporter = reporter
        req = run_json["request"]
        resolved = _recorded_request(run_dir, run_json)
        if resolved["task"].spec_hash != run_json["task_spec_hash"]:
            raise SpecError(
                f"{run_dir}: the task spec changed since the run started "
                "(spec hash differs); start a new run"
            )
        self.baseline: BaselineSpec = resolved["baseline"]
        self.protocol: Protocol = resolved["protocol"]
        self.seed: int = resolved["seed"]
        self.task_name = req["task"]
        self.task_overrides = resolved["task_overrides"]
        self.task_spec: Any = resolved["task"]
        """The task spec the run trains on (overrides applied)."""
        self.curve: list[dict[str, Any]] = []
        self.timings = {"train_s": 0.0, "eval_s": 0.0, "checkpoint_s": 0.0}
        self._training_cost: dict[str, int] | None = None
        self._policy_sha256: str | None = None
        """sha256 of ``results.onnx`` when the final evaluation ran through it."""
        self._learner: dict[str, Any] | None = None
        """``provenance.learner``: family, version, threads and how this machine computed."""
        self._shield: dict[str, Any] | None = None
        """``provenance.shield``: the evaluation env's shields, outside in; None if none."""
        self._resumed_mid_segment = False
        """Whether the checkpoint resumed from was written between two evaluations."""
        self._git = git_state() if git is None else git
        """The commit this process runs, read when it starts the run (``git``: already read
        for ``run.json``) or resumes it: the code it imported. Read again when the results are
        written, it could name a later commit (one made while a long run trained)."""

    # ----------------------------------------------------------------- construction
    @classmethod
    def start(cls, req: RunRequest, out: Path, reporter: Reporter | None = None) -> Run:
        resolved = resolve_request(req)
        out = Path(out)
        if out.exists() and any(out.iterdir()):
            raise FileExistsError(
                f"output folder {out} exists and is not empty; pass --resume {out} to continue "
                "it, or choose another --out"
            )
        _check_learner(req, resolved)
        out.mkdir(parents=True, exist_ok=True)
        run_json = _new_run_json(req, resolved)
        atomic_write_json(out / "run.json", run_json)
        return cls(out, run_json, reporter, git=run_json["git"])

    @classmethod
    def resume(cls, run_dir: Path, reporter: Reporter | None = None) -> Run:
        run_dir = Path(run_dir)
        if not (run_dir / "run.json").is_file():
            raise FileNotFoundError(f"{run_dir} is not a run folder (no run.json)")
        return cls(run_dir, read_json(run_dir / "run.json"), reporter)

    @classmethod
    def extend(cls, run_dir: Path, steps: int, reporter: Reporter | None = None) -> Run:
        """Raise a run's budget to ``steps`` env steps; ``execute`` then continues from its
        last checkpoint like any resumed run (the evaluation interval is pinned, so the curve
        keeps its grid; like a resume, the episode in progress at the checkpoint restarts from
        a seed the checkpoint fixes, so an extension is reproducible bit for bit but is not
        the uninterrupted run of ``steps``). A finished run's results move to
        ``results-<old steps>.json``; ``run.json`` records the extension."""
        run = cls.resume(run_dir, reporter)
        old = run.protocol.total_env_steps
        if steps <= old:
            raise ValueError(f"--steps {steps} must exceed the run's budget ({old}) to extend it")
        meta = dict(run.meta)
        request = dict(meta["request"])
        request["overrides"] = {
            "protocol.eval_every_steps": run.protocol.eval_every_steps,
            **request["overrides"],
        }
        request["steps"] = steps
        meta["request"] = request
        meta["extended"] = [
            *meta.get("extended", []),
            {"from_steps": old, "to_steps": steps, "at": datetime.now(UTC).isoformat()},
        ]
        # The run's own protocol (run.json's, not its file's) with the larger budget; its
        # evaluation interval stays, so the curve keeps its grid.
        meta["protocol"] = {**run.protocol.model_dump(mode="json"), "total_env_steps": steps}
        extended = cls(run.dir, meta, reporter)
        finished = run.dir / "results.json"
        if finished.is_file():
            os.replace(finished, run.dir / f"results-{old}.json")
        atomic_write_json(run.dir / "run.json", meta)
        return extended

    def make_env(self, reward: str | None = None) -> Any:
        baseline = (
            self.baseline if reward is None else self.baseline.model_copy(update={"reward": reward})
        )
        return baseline_env(self.task_name, baseline, overrides=self.task_overrides or None)

    # ----------------------------------------------------------------- checkpoints
    @property
    def _ckpt_root(self) -> Path:
        return checkpoints_dir(self.dir)

    def latest_checkpoint(self) -> Path | None:
        return latest_checkpoint(self.dir)

    def _save_checkpoint(
        self, model: Any, callback: ConstraintCallback, multipliers: Any, mid_segment: bool
    ) -> None:
        t0 = time.perf_counter()
        state = {
            "curve": self.curve,
            "multipliers": None if multipliers is None else multipliers.state_dict(),
            "callback": callback.state_dict(),
            "timings": self.timings,
            "mid_segment": mid_segment,
        }
        checkpoint.save(self._ckpt_root, model, state, self.protocol.checkpoints_kept)
        self.timings["checkpoint_s"] += time.perf_counter() - t0

    # ----------------------------------------------------------------- evaluation
    def _evaluate(self, policy: Any, env: Any, episodes: int) -> dict[str, Any]:
        t0 = time.perf_counter()
        seeds = self.protocol.eval_seeds(episodes)
        block = evaluation_block(self.task_name, env, seeds, evaluate(env, policy, seeds))
        self.timings["eval_s"] += time.perf_counter() - t0
        return block

    # ----------------------------------------------------------------- the loop
    def execute(self) -> Path:
        """Train (or continue) to the budget, evaluate, write ``results.json``; return its path."""
        import torch

        torch.set_num_threads(self.protocol.torch_threads)
        eval_env = self.make_env()
        if registry.family_of(self.baseline).learns:
            model, steps = self._train(eval_env)
            policy = self._final_policy(model)
        else:
            policy, steps = registry.reference_policy(self.baseline, eval_env, self.seed), 0
            self._learner = registry.family_of(self.baseline).record()
        final = self._evaluate(policy, eval_env, self.protocol.final_eval_episodes)
        self._shield = shield_record(eval_env)
        results = self._results(final, steps)
        path = self.dir / "results.json"
        atomic_write_json(path, results)
        return path

    def _final_policy(self, model: Any) -> Any:
        """The policy of the final evaluation: the exported ONNX actor (``results.onnx``
        beside ``results.json``, sha256 in its provenance) when the ``onnx`` extra is
        installed, so that ``sdrl-bench verify`` re-runs the file's episodes with the very
        same arithmetic (torch's and onnxruntime's actions differ by up to 1e-5, which moves
        contact-rich episodes); otherwise the torch model itself."""
        if registry.family_of(self.baseline).actor is None:
            return model
        try:
            import onnx  # noqa: F401
            import onnxruntime  # noqa: F401
        except ImportError:
            return model
        from sdrl_bench.config.files import file_sha256

        from .export import export_policy
        from .onnx_policy import OnnxPolicy

        path, _ = export_policy(self.dir, self.dir / "results.onnx")
        self._policy_sha256 = file_sha256(path)
        return OnnxPolicy(path)

    def _train(self, eval_env: Any) -> tuple[Any, int]:
        from stable_baselines3.common.logger import configure

        multipliers = registry.make_multiplier_state(self.baseline, self.protocol)
        env = self.make_env()
        window = self.baseline.multiplier.window_episodes if self.baseline.multiplier else 10
        callback = ConstraintCallback(
            multipliers,
            window,
            registry.family_of(self.baseline).multiplier_update,
            self.reporter,
        )
        latest = self.latest_checkpoint()
        if latest is None:
            model = registry.build_learner(self.baseline, env, self.seed, multipliers)
        else:
            model = self._restore(latest, env, multipliers, callback)
        spec = registry.run_demonstrations(self.baseline, self.protocol)
        if spec is not None:
            demonstrations.attach(model, spec, self.task_spec)
        model.set_logger(configure(str(self.dir / "tb"), ["tensorboard"]))
        with StopOnSignal(chunk_steps=CHUNK_STEPS) as signals:
            self._train_loop(model, eval_env, callback, multipliers, signals)
        self._training_cost = callback.training_cost_by_name()
        self._learner = {
            **registry.family_of(self.baseline).record(model),
            "torch_threads": self.protocol.torch_threads,
        }
        return model, int(model.num_timesteps)

    def _train_loop(
        self,
        model: Any,
        eval_env: Any,
        callback: ConstraintCallback,
        multipliers: Any,
        signals: StopOnSignal,
    ) -> None:
        total = self.protocol.total_env_steps
        every = self.protocol.eval_every_steps
        segment_started = self._resumed_mid_segment
        family = registry.family_of(self.baseline)
        while model.num_timesteps < total:
            next_eval = min(total, (model.num_timesteps // every + 1) * every)
            while model.num_timesteps < next_eval:
                t0 = time.perf_counter()
                family.continue_segment(model, segment_started)
                model.learn(
                    min(CHUNK_STEPS, next_eval - model.num_timesteps),
                    callback=callback,
                    reset_num_timesteps=False,
                    progress_bar=False,
                )
                segment_started = True
                self.timings["train_s"] += time.perf_counter() - t0
                if signals.requested:
                    # Between two chunks: a checkpoint off the evaluation grid, which the
                    # resumed run continues exactly (it evaluates at the next grid step).
                    self._save_checkpoint(model, callback, multipliers, mid_segment=True)
                    raise RunInterrupted(self.dir, int(model.num_timesteps))
            segment_started = False
            block = self._evaluate(model, eval_env, self.protocol.eval_episodes)
            block["env_steps"] = int(model.num_timesteps)
            block["training_cost"] = callback.training_cost_by_name()
            self.curve.append(block)
            success = float(np.mean([e["success"] for e in block["episodes"]]))
            callback.extra["eval_success_rate"] = success
            callback.extra["evaluations"] = len(self.curve)
            if self.reporter is not None:
                self.reporter(int(model.num_timesteps), callback.stats())
            self._save_checkpoint(model, callback, multipliers, mid_segment=False)

    def _restore(self, path: Path, env: Any, multipliers: Any, callback: ConstraintCallback) -> Any:
        state = checkpoint.read_state(path)
        model = registry.load_learner(self.baseline, str(path / "model.zip"), env, multipliers)
        if (path / "replay_buffer.pkl").is_file():
            model.load_replay_buffer(path / "replay_buffer.pkl")
            registry.family_of(self.baseline).attach_multipliers(model, multipliers)
        if multipliers is not None and state["multipliers"] is not None:
            multipliers.load_state_dict(state["multipliers"])
        callback.load_state_dict(state["callback"])
        self.curve = state["curve"]
        self.timings = state["timings"]
        checkpoint.restore_generators(path)
        # Older checkpoints were written on the evaluation grid or at a signal mid-segment.
        self._resumed_mid_segment = bool(
            state.get("mid_segment", state["num_timesteps"] % self.protocol.eval_every_steps)
        )
        reason = checkpoint.continue_episode(model, path, self.seed)
        if reason is not None:
            log.warning("resuming with a new episode, not the one in progress: %s", reason)
        resume = {
            "from_steps": int(state["num_timesteps"]),
            "exact": reason is None,
            "reason": reason,
            "git": self._git,
        }
        self.meta["resumes"] = [*self.meta.get("resumes", []), resume]
        atomic_write_json(self.dir / "run.json", self.meta)
        return model

    def _results(self, final: dict[str, Any], steps: int) -> dict[str, Any]:
        meta = self.meta
        return results_document(
            run={
                "algo": self.baseline.name,
                "created": meta["created"],
                "finished": datetime.now(UTC).isoformat(),
            },
            spec=self.task_spec,
            seed=self.seed,
            protocol_name=self.protocol.name,
            provenance_extra={
                "git": meta.get("git", self._git),  # the code the run started with
                "task_spec": meta["task_spec"],
                "task_overrides": self.task_overrides,
                "baseline": meta["baseline"],
                "protocol": meta["protocol"],
                **({"policy_sha256": self._policy_sha256} if self._policy_sha256 else {}),
                **({"learner": self._learner} if self._learner else {}),
                **({"shield": self._shield} if self._shield else {}),
            },
            training=training_block(
                steps, self.timings, self._training_cost, self.meta.get("resumes", [])
            ),
            curve=self.curve,
            final=final,
        )


def run(req: RunRequest, out: Path, reporter: Reporter | None = None) -> Path:
    return Run.start(req, out, reporter).execute()


def resume(run_dir: Path, reporter: Reporter | None = None) -> Path:
    return Run.resume(run_dir, reporter).execute()
