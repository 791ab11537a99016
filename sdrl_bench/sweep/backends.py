"""Where the runs of a sweep execute. Each run is a subprocess of the normal runner
(``python -m sdrl_bench.cli run ...``), so a crash of one run never takes the sweep down.

* ``LocalBackend``: a pool of ``workers`` concurrent subprocesses on this machine.
* ``RayBackend``: one Ray task per run (``num_cpus`` per task, optional GPUs), on a local Ray
  instance by default or an existing cluster (``address``); results and checkpoints go to the
  sweep's output folder, which must be shared storage on a multi-node cluster.
"""

from __future__ import annotations

import signal
import socket
import subprocess
import sys
import threading
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import IO, Any
from urllib.parse import urlparse


def _open_log(log_path: str) -> IO[bytes]:
    Path(log_path).parent.mkdir(parents=True, exist_ok=True)
    return open(log_path, "ab")


def start_command(
    args: list[str], log: IO[bytes], new_session: bool = False
) -> subprocess.Popen[bytes]:
    """Start ``sdrl-bench ARGS`` (one sweep cell) with stdout and stderr going to ``log``."""
    return subprocess.Popen(
        [sys.executable, "-m", "sdrl_bench.cli", *args],
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=new_session,
    )


def run_command(args: list[str], log_path: str) -> int:
    """Run one sweep cell; stdout and stderr go to its log. Returns the exit code."""
    with _open_log(log_path) as log:
        return start_command(args, log).wait()


class LocalBackend:
    """Runs as child processes in their own sessions: a terminal's Ctrl-C reaches only the
    sweep, which forwards one SIGINT to each run (``interrupt``), so every run checkpoints
    once instead of aborting on a second signal."""

    def __init__(self, workers: int) -> None:
        if workers < 1:
            raise ValueError(f"--workers must be at least 1, got {workers}")
        self.workers = workers
        self._pool = ThreadPoolExecutor(max_workers=workers)
        self._procs: set[subprocess.Popen[bytes]] = set()
        self._lock = threading.Lock()
        self._stopping = False

    def _run(self, args: list[str], log_path: str) -> int:
        with _open_log(log_path) as log:
            with self._lock:
                if self._stopping:
                    return 130
                proc = start_command(args, log, new_session=True)
                self._procs.add(proc)
            try:
                return proc.wait()
            finally:
                with self._lock:
                    self._procs.discard(proc)

    def submit(self, args: list[str], log_path: str) -> Future[int]:
        return self._pool.submit(self._run, args, log_path)

    def interrupt(self) -> None:
        """Ask every running run to checkpoint and stop; start no new one."""
        with self._lock:
            self._stopping = True
            for proc in self._procs:
                if proc.poll() is None:
                    proc.send_signal(signal.SIGINT)

    def shutdown(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


def _check_reachable(address: str, timeout_s: float = 3.0) -> None:
    """Fail within seconds on a cluster address nothing listens at (Ray itself can hang)."""
    if address in ("auto", "local"):
        return
    parsed = urlparse(address if "://" in address else f"ray://{address}")
    host, port = parsed.hostname, parsed.port or 10001
    if host is None:
        raise ValueError(f"invalid Ray address {address!r}; use auto or ray://HOST:PORT")
    try:
        with socket.create_connection((host, port), timeout=timeout_s):
            pass
    except OSError as err:
        raise ConnectionError(f"Ray cluster at {address} is unreachable: {err}") from None


class RayBackend:
    def __init__(
        self,
        workers: int,
        address: str | None = None,
        cpus_per_run: float = 1.0,
        gpus_per_run: float = 0.0,
    ) -> None:
        if workers < 1:
            raise ValueError(f"--workers must be at least 1, got {workers}")
        try:
            import ray
        except ImportError:
            raise ValueError("the ray backend needs Ray: pip install 'sdrl-bench[ray]'") from None
        self._ray = ray
        if address:
            _check_reachable(address)
        if not ray.is_initialized():
            kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
            if address:
                kwargs["address"] = address
            else:
                kwargs["num_cpus"] = max(workers * cpus_per_run, 1)
            try:
                ray.init(**kwargs)
            except ConnectionError as err:
                raise ConnectionError(f"cannot connect to Ray at {address}: {err}") from None
        self._remote = ray.remote(num_cpus=cpus_per_run, num_gpus=gpus_per_run)(run_command)
        self._futures: list[Any] = []
        self._pool = ThreadPoolExecutor(max_workers=workers)

    def submit(self, args: list[str], log_path: str) -> Future[int]:
        ref = self._remote.remote(args, log_path)
        get: Callable[[], int] = lambda: int(self._ray.get(ref))  # noqa: E731
        return self._pool.submit(get)

    def shutdown(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)
        self._ray.shutdown()


def make_backend(name: str, workers: int, address: str | None = None) -> Any:
    if name == "local":
        if address:
            raise ValueError("--address is for --backend ray")
        return LocalBackend(workers)
    if name == "ray":
        return RayBackend(workers, address)
    raise ValueError(f"unknown backend {name!r}; valid backends: local, ray")
