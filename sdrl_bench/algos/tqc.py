"""sb3-contrib's TQC, trained with the fused quantile Huber loss of ``quantile_loss``.

Same algorithm, hyperparameters and saved format as ``sb3_contrib.TQC`` (a model saved by one
loads in the other); only the critic loss is computed another way, about 1.45 times faster per
gradient step on a CPU with the paper's networks (``benchmarks/train_speed.py``).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import sb3_contrib
from sb3_contrib.tqc import tqc as sb3_tqc_module

from sdrl_bench.algos.quantile_loss import quantile_huber_loss


@contextmanager
def fused_quantile_loss() -> Iterator[None]:
    """Make sb3-contrib's TQC ``train`` use the fused loss while the block runs. ``train``
    looks the loss up in its module's globals at each call: the only seam it offers short of
    copying ``train``. The swap is undone on exit, so plain ``sb3_contrib.TQC`` is unaffected."""
    original = sb3_tqc_module.quantile_huber_loss
    sb3_tqc_module.quantile_huber_loss = quantile_huber_loss
    try:
        yield
    finally:
        sb3_tqc_module.quantile_huber_loss = original


class TQC(sb3_contrib.TQC):
    """TQC whose gradient steps use the fused quantile Huber loss."""

    def train(self, gradient_steps: int, batch_size: int = 64) -> None:
        with fused_quantile_loss():
            super().train(gradient_steps, batch_size)
