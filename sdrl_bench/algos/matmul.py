"""Which library multiplies the learner's matrices: the BLAS torch links (MKL) or oneDNN.

torch sends a float32 ``nn.Linear``, ``mm`` or ``bmm`` on a CPU to MKL. MKL picks its kernels
by CPU vendor as well as by instruction set, and on AMD CPUs it runs its AVX2 kernels even
where AVX-512 is there; oneDNN's matmul, which torch also ships
(``torch.ops.mkldnn._linear_pointwise``), picks kernels by instruction set alone. So the
gradient step (``TQC.train``) can run its products through either:

- ``"blas"``: torch's own ops (MKL), the critic loss ``torch.compile``-d;
- ``"onednn"``: every product, forward and both gradients, through oneDNN: the ReLU MLPs
  (critics, the actor's hidden layers and heads) as ``onednn_mlp`` ensembles, critics with
  LayerNorms layer by layer (``linear``); the quantile loss and its gradient compiled
  (``critic_loss.CriticLoss``);
- ``"auto"`` (the default): ``"onednn"`` on a non-Intel x86-64 CPU with AVX-512 where torch
  has oneDNN, else ``"blas"``. The instruction set decides, not the vendor alone: on an AMD
  CPU with AVX2 only (Zen 1 to Zen 3) MKL's AVX2 kernels are the CPU's own and oneDNN's
  eager step was the slower path, while on an AMD CPU with AVX-512 MKL leaves half of the
  vector width unused (``docs/performance.md`` has the side-by-side figures per CPU kind).
  The choice depends on the machine only (never on a timing), and the results file records
  it (``provenance.learner.matmul``), so a retrain on the same kind of CPU repeats it.

The two differ in float32 rounding only (the equivalence tests hold both to sb3-contrib's
step). oneDNN on one thread is deterministic: the same inputs give the same bits.
"""

from __future__ import annotations

import torch

from sdrl_bench.config.cpu import CpuKind, this_cpu

MATMUL_CHOICES = ("auto", "blas", "onednn")


def onednn_available() -> bool:
    """Whether this torch build has oneDNN and its fused linear op."""
    return bool(torch.backends.mkldnn.is_available()) and hasattr(
        torch.ops.mkldnn, "_linear_pointwise"
    )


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
    return auto_choice(this_cpu())


def auto_choice(cpu: CpuKind) -> str:
    """What ``"auto"`` picks on a CPU of kind ``cpu`` (where torch has oneDNN)."""
    x86 = cpu.machine.lower() in ("x86_64", "amd64")
    mkl_narrow = cpu.vendor is not None and cpu.vendor != "GenuineIntel" and cpu.isa == "avx512"
    return "onednn" if x86 and mkl_narrow else "blas"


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
        # measured (docs/performance-history.md).
        grad_w = product(grad.t(), x.t()) if needs[1] else None
        grad_b = grad.sum(0) if len(needs) > 2 and needs[2] else None
        return grad_x, grad_w, grad_b


def linear(x: torch.Tensor, weight: torch.Tensor, bias: torch.Tensor | None) -> torch.Tensor:
    """``torch.nn.functional.linear`` of a 2-D float32 ``x`` through oneDNN (needs
    ``onednn_available()``)."""
    return _OnednnLinear.apply(x, weight, bias)
