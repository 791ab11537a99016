"""Graceful interruption of a training run: the first SIGINT (Ctrl-C) or SIGTERM asks the run to
stop at the end of its current chunk of training (``runner.CHUNK_STEPS`` env steps at most), write
a checkpoint and exit; a second one aborts at once."""

from __future__ import annotations

import signal
import threading
from pathlib import Path
from types import FrameType
from typing import Any

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class RunInterrupted(Exception):
    """The run stopped on a signal after writing a checkpoint at ``env_steps``."""

    def __init__(self, run_dir: Path, env_steps: int) -> None:
        super().__init__(
            f"interrupted at step {env_steps}; resume with: sdrl-bench run --resume {run_dir}"
        )
        self.run_dir = run_dir
        self.env_steps = env_steps


class StopOnSignal:
    """Context manager: while active, the first signal sets ``requested``; the second restores
    the previous handlers and raises ``KeyboardInterrupt`` (abort without a checkpoint).

    Handlers can only be installed from the main thread; elsewhere (a Ray worker thread) it is
    inert and the process's own handling applies.
    """

    def __init__(self) -> None:
        self.requested = False
        self._previous: dict[int, Any] = {}

    def __enter__(self) -> StopOnSignal:
        if threading.current_thread() is threading.main_thread():
            for sig in SIGNALS:
                self._previous[sig] = signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc: object) -> None:
        self._restore()

    def _restore(self) -> None:
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        self._previous.clear()

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.requested:
            self._restore()
            raise KeyboardInterrupt
        self.requested = True
