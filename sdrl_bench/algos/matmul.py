"""Which library multiplies the learner's matrices: the BLAS torch links (MKL) or oneDNN.

torch sends a float32 ``nn.Linear``, ``mm`` or ``bmm`` on a CPU to MKL. MKL picks its kernels
by CPU vendor as well as by instruction set, and on AMD CPUs it runs its AVX2 kernels even
where AVX-512 is there: measured on an AMD EPYC (Zen 5, AVX-512, one core), a 256 x 256 by
256 x 256 product ran at 81 GFLOP/s through MKL and at 164 through oneDNN's matmul, which torch
also ships (``torch.ops.mkldnn._linear_pointwise``) and which picks kernels by instruction set
alone; the two gradient products of a linear layer likewise (82 against 165, 78 against 172).
On the Intel Xeon MKL itself reached 157 GFLOP/s. So the gradient step (``TQC.train``) can run
its products through oneDNN:

- ``"blas"`` (the default): torch's own ops (MKL), the critic loss ``torch.compile``-d;
- ``"onednn"``: every product, forward and both gradients, through oneDNN: the ReLU MLPs
  (critics, the actor's hidden layers and heads) as ``onednn_mlp`` ensembles, critics with
  LayerNorms layer by layer (``linear``); the quantile loss and its gradient compiled
  (``critic_loss.CriticLoss``);
- ``"auto"``: ``"onednn"`` on a non-Intel x86-64 CPU where torch has oneDNN, else ``"blas"``.
  The choice depends on the machine only (never on a timing).

``"blas"`` stays the default because it is the arithmetic every official entry was trained
with: on the same kind of machine a rerun repeats it. Measured with
``benchmarks/train_speed.py`` on the Zen 5 (gradient steps/s, one fresh process per learner,
a noisy shared host): oneDNN took the default size from 42.0 to 51.5 on one thread (2.04x
stock sb3-contrib against 1.66x) but not on two (56.5 against 62.4: its small products gain
little from the second thread, and the BLAS path's loss is compiled whole), and the authors'
size from 5.3 to 6.3 on one thread (2.29x stock) and from 8.7 to 9.7 on two. With the step
written out (``onednn_mlp``, ``actor_step``) and the learners timed interleaved, the same CPU
later gave 2.80x stock on one thread and 2.24x on two at the default size, 3.20x and 2.87x
at the authors' (README, Speed). A baseline
turns it on with ``hyperparameters.matmul: onednn``; the results file records the choice in
effect (``provenance.learner``).

The two differ in float32 rounding only (the equivalence tests hold both to sb3-contrib's
step). oneDNN on one thread is deterministic: the same inputs give the same bits.
"""

from __future__ import annotations

import functools
import platform
from pathlib import Path

import torch

MATMUL_CHOICES = ("auto", "blas", "onednn")


def onednn_available() -> bool:
    """Whether this torch build has oneDNN and its fused linear op."""
    return bool(torch.backends.mkldnn.is_available()) and hasattr(
        torch.ops.mkldnn, "_linear_pointwise"
    )


def cpuinfo_field(key: str) -> str | None:
    """The first ``key`` line's value in ``/proc/cpuinfo`` (Linux), or None."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith(key):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return None


@functools.cache
def cpu_vendor() -> str | None:
    """The CPU's vendor string (``GenuineIntel``, ``AuthenticAMD``, ...), or None if unknown."""
    return cpuinfo_field("vendor_id")


def resolve(choice: str) -> str:
    """``"blas"`` or ``"onednn"`` for a requested ``choice`` (one of ``MATMUL_CHOICES``)."""
    if choice not in MATMUL_CHOICES:
        raise ValueError(f"matmul must be one of {', '.join(MATMUL_CHOICES)}; got {choice!r}")
    if choice == "blas":
        return "blas"
    if not onednn_available():
        if choice == "onednn":
            raise ValueError("matmul='onednn': this torch build has no oneDNN (mkldnn)")
        return "blas"
    if choice == "onednn":
        return "onednn"
    x86 = platform.machine().lower() in ("x86_64", "amd64")
    vendor = cpu_vendor()
    return "onednn" if x86 and vendor is not None and vendor != "GenuineIntel" else "blas"


_linear_op = torch.ops.mkldnn._linear_pointwise if onednn_available() else None


def product(
    a: torch.Tensor,
    b_rows: torch.Tensor,
    bias: torch.Tensor | None = None,
    relu: bool = False,
) -> torch.Tensor:
    """``a @ b_rows.T (+ bias)``, then ReLU if ``relu`` (fused: oneDNN's post-op), through
    oneDNN (``a`` (M, K), ``b_rows`` (N, K)). oneDNN copies a non-contiguous ``a`` first; a
    transposed ``b_rows`` it reads in place."""
    assert _linear_op is not None
    return _linear_op(a, b_rows, bias, "relu" if relu else "none", [], "")


class _OnednnLinear(torch.autograd.Function):
    """``x @ weight.T + bias`` with oneDNN products forward and backward; only the gradients
    that are needed are computed (the actor update asks for none of the critics')."""

    @staticmethod
    def forward(  # type: ignore[override]
        ctx: torch.autograd.function.FunctionCtx,
        x: torch.Tensor,
        weight: torch.Tensor,
        bias: torch.Tensor | None,
    ) -> torch.Tensor:
        ctx.save_for_backward(x, weight)
        return product(x, weight, bias)

    @staticmethod
    def backward(  # type: ignore[override]
        ctx: torch.autograd.function.FunctionCtx, grad: torch.Tensor
    ) -> tuple[torch.Tensor | None, ...]:
        x, weight = ctx.saved_tensors  # type: ignore[attr-defined]
        needs = ctx.needs_input_grad  # type: ignore[attr-defined]
        grad_x = product(grad, weight.t()) if needs[0] else None
        # On the transposed views: oneDNN on them beat copy + product at every layer shape
        # measured on the Zen 5 (256 x 256 x 256: 313 against 359 us).
        grad_w = product(grad.t(), x.t()) if needs[1] else None
        grad_b = grad.sum(0) if len(needs) > 2 and needs[2] else None
        return grad_x, grad_w, grad_b


def linear(x: torch.Tensor, weight: torch.Tensor, bias: torch.Tensor | None) -> torch.Tensor:
    """``torch.nn.functional.linear`` of a 2-D float32 ``x`` through oneDNN (needs
    ``onednn_available()``)."""
    return _OnednnLinear.apply(x, weight, bias)
