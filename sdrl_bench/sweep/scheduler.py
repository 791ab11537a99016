"""Runs a sweep's grid on a backend: skips finished cells, resumes interrupted ones, retries
failures, and reports the grid live (queued / running / done / failed, steps, ETA)."""

from __future__ import annotations

import json
import shutil
import time
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sdrl_bench.config.files import read_json
from sdrl_bench.run.layout import flat_name, latest_pointer

from .grid import GridRun, SweepSpec, expand_grid

Reporter = Callable[[list[GridRun], float], None]


@dataclass
class SweepResult:
    runs: list[GridRun]
    submit_dir: Path

    @property
    def done(self) -> list[GridRun]:
        return [r for r in self.runs if r.status in ("done", "cached")]

    @property
    def failed(self) -> list[GridRun]:
        return [r for r in self.runs if r.status == "failed"]


def command_for(run: GridRun) -> list[str]:
    if run.state() == "interrupted":
        return ["run", "--resume", str(run.out)]
    req = run.request
    args = [
        "run",
        "--algo",
        req.algo,
        "--task",
        req.task,
        "--seed",
        str(req.seed),
        "--config",
        req.config,
        "--out",
        str(run.out),
    ]
    if req.steps is not None:
        args += ["--steps", str(req.steps)]
    for key, value in req.overrides.items():
        args += ["--set", f"{key}={json.dumps(value)}"]
    return args


def _progress(run: GridRun) -> int:
    pointer = latest_pointer(run.out)
    try:
        return int(read_json(pointer)["num_timesteps"])
    except (OSError, ValueError, KeyError):
        return run.steps_done


def _log_path(logs: Path, run: GridRun) -> Path:
    return logs / f"{flat_name(run.task, run.algo, run.seed)}.log"


def _log_tail(path: Path, lines: int = 5) -> str:
    try:
        return "\n".join(path.read_text(errors="replace").splitlines()[-lines:])
    except OSError:
        return "(no log)"


def run_sweep(
    spec: SweepSpec,
    out: Path,
    backend: Any,
    reporter: Reporter | None = None,
    poll_s: float = 0.5,
    runs: list[GridRun] | None = None,
) -> SweepResult:
    """Run the grid's unfinished runs on ``backend``; ``runs`` is ``expand_grid(spec, out)``
    when the caller already expanded it (to validate every name before starting a backend)."""
    out = Path(out)
    if runs is None:
        runs = expand_grid(spec, out)  # validates every name before anything starts
    logs = out / "logs"
    pending: list[GridRun] = []
    for run in runs:
        if run.state() == "done":
            run.status, run.steps_done = "cached", run.total_steps
        else:
            pending.append(run)
    started = time.monotonic()
    active: dict[int, tuple[GridRun, Future[int]]] = {}

    def launch(run: GridRun) -> None:
        # A first attempt that died before writing run.json leaves a folder Run.start refuses.
        if run.out.exists() and not (run.out / "run.json").exists():
            shutil.rmtree(run.out)
        run.attempts += 1
        run.status = "running"
        log = _log_path(logs, run)
        active[id(run)] = (run, backend.submit(command_for(run), str(log)))

    try:
        for run in pending:
            launch(run)
        while active:
            for key, (run, future) in list(active.items()):
                run.steps_done = _progress(run)
                if not future.done():
                    continue
                del active[key]
                code = future.result() if future.exception() is None else -1
                if code == 0 and run.state() == "done":
                    run.status, run.steps_done, run.error = "done", run.total_steps, None
                elif run.attempts <= spec.retries:
                    run.status = "retrying"
                    launch(run)
                else:
                    log = _log_path(logs, run)
                    run.status = "failed"
                    run.error = f"exit code {code}; log {log}:\n{_log_tail(log)}"
            if reporter is not None:
                reporter(runs, time.monotonic() - started)
            if active:
                time.sleep(poll_s)
    except KeyboardInterrupt:
        interrupt = getattr(backend, "interrupt", None)
        if interrupt is not None:
            interrupt()  # each run checkpoints; shutdown below waits for them
        raise
    finally:
        backend.shutdown()
    return SweepResult(runs, _submission_folder(runs, out))


def _submission_folder(runs: list[GridRun], out: Path) -> Path:
    """Copies of every finished results file, named for ``sdrl-bench submit``, with a learned
    cell's exported policy and sidecar beside it (``NAME.onnx``, ``NAME.onnx.json``), which
    ``submit`` carries onto the board and ``verify`` re-runs."""
    from sdrl_bench.run.export import sidecar_path

    folder = out / "submit"
    folder.mkdir(parents=True, exist_ok=True)
    for run in runs:
        if run.status in ("done", "cached"):
            name = flat_name(run.task, run.algo, run.seed)
            shutil.copyfile(run.out / "results.json", folder / f"{name}.json")
            policy = run.out / "results.onnx"
            if policy.is_file():
                shutil.copyfile(policy, folder / f"{name}.onnx")
                shutil.copyfile(sidecar_path(policy), sidecar_path(folder / f"{name}.onnx"))
    return folder
