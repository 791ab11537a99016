"""Graceful interruption of a training run: the first SIGINT (Ctrl-C) or SIGTERM asks the run to
stop at the end of its current chunk of training (``runner.CHUNK_STEPS`` env steps at most), write
a checkpoint and exit; a second one aborts at once."""

from __future__ import annotations

import signal
import sys
import threading
from collections.abc import Callable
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

    NOTICE = (
        "stopping after this chunk of training (at most {steps} env steps), then writing a "
        "checkpoint; press Ctrl-C again to abort without one"
    )

    def __init__(self, notice: Callable[[str], None] | None = None, chunk_steps: int = 64) -> None:
        self.requested = False
        self._previous: dict[int, Any] = {}
        self._notice = _to_stderr if notice is None else notice
        """Says at once that the signal was heard (the stop itself waits for the chunk)."""
        self._chunk_steps = chunk_steps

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
        self._notice(self.NOTICE.format(steps=self._chunk_steps))


def _to_stderr(message: str) -> None:
    sys.stderr.write(f"\n{message}\n")
    sys.stderr.flush()
