"""An exported policy run by onnxruntime alone (no torch): the same ``predict`` interface as an
SB3 model, so the one episode loop evaluates it."""

from __future__ import annotations

from pathlib import Path

import numpy as np


class OnnxPolicy:
    def __init__(self, path: Path | str) -> None:
        import onnxruntime

        self.path = Path(path)
        options = onnxruntime.SessionOptions()
        options.intra_op_num_threads = 1  # one small MLP per step: threads only add overhead
        self.session = onnxruntime.InferenceSession(
            str(self.path), options, providers=["CPUExecutionProvider"]
        )
        self.input = self.session.get_inputs()[0].name

    def predict(
        self,
        obs: np.ndarray,
        state: object = None,
        episode_start: object = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, None]:
        batch = np.asarray(obs, dtype=np.float32)
        single = batch.ndim == 1
        action = self.session.run(None, {self.input: batch[None] if single else batch})[0]
        return (action[0] if single else action), None
