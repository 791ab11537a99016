"""The quantile Huber loss of QR-DQN / TQC with its gradient computed in the forward pass.

sb3-contrib's ``quantile_huber_loss`` builds the loss from a dozen elementwise tensor
operations over the pairwise-difference tensor (batch x critics x quantiles x target
quantiles: 256 x 5 x 25 x 115 = 3.7 M values for the paper's TQC), and autograd replays about
as many to differentiate it. On a CPU those passes, not the 3x512 networks, took about half of
each TQC gradient step. The loss has a closed-form gradient, so this module computes value
and gradient together in a few in-place passes and hands autograd only the small result.

Same mathematics as sb3-contrib (it is tested against it, values and gradients), summed in
another order, so results agree to float32 rounding, not bit for bit.

With ``compiled=True`` the value and gradient come from one ``torch.compile``-d kernel (one
fused loop instead of about ten passes over the pairwise tensor: about 2.5x faster at the
default TQC size and 5x at the paper's on one core here). It is compiled once per shape and
process (about 8 s, less when inductor's on-disk cache already holds it); if compilation fails
(no C++ compiler, say) the eager passes are used and the reason is logged once.

With ``d = target - current`` (pairwise), ``c = clip(d, -1, 1)`` and the quantile weight
``w = |tau - 1{d < 0}|``: ``huber(d) = c * (d - c / 2)``, the loss is the mean (or the sum
over current quantiles, then the mean) of ``w * huber(d)``, and its derivative with respect
to ``d`` is ``w * c``.
"""

from __future__ import annotations

import logging

import torch

log = logging.getLogger(__name__)


def _loss_and_grad(
    current: torch.Tensor, target: torch.Tensor, cum_prob: torch.Tensor, divisor: float
) -> tuple[torch.Tensor, torch.Tensor]:
    """Value and d(value)/d(current), out of place (the form ``torch.compile`` fuses)."""
    delta = target.unsqueeze(-2) - current.unsqueeze(-1)
    clipped = delta.clamp(-1.0, 1.0)
    weighted = clipped.clamp_max(0.0) * (1.0 - 2.0 * cum_prob) + clipped * cum_prob
    loss = (weighted * (delta - 0.5 * clipped)).sum() / divisor
    return loss, weighted.sum(dim=-1) * (-1.0 / divisor)


_compiled_kernel: object = None
"""None: not compiled yet; False: compilation failed (eager from then on); else the kernel."""


def _compiled(
    current: torch.Tensor, target: torch.Tensor, cum_prob: torch.Tensor, divisor: float
) -> tuple[torch.Tensor, torch.Tensor] | None:
    """The compiled kernel's result, or None when compilation is unavailable."""
    global _compiled_kernel
    if _compiled_kernel is False:
        return None
    if _compiled_kernel is None:
        _compiled_kernel = torch.compile(_loss_and_grad, dynamic=False, fullgraph=True)
    try:
        return _compiled_kernel(current, target, cum_prob, divisor)  # type: ignore[operator]
    except Exception as err:  # inductor reports a missing toolchain in many ways
        log.warning("quantile loss: torch.compile failed (%s); using the eager kernel", err)
        _compiled_kernel = False
        return None


class _QuantileHuberLoss(torch.autograd.Function):
    @staticmethod
    def forward(  # type: ignore[override]
        ctx: torch.autograd.function.FunctionCtx,
        current: torch.Tensor,
        target: torch.Tensor,
        cum_prob: torch.Tensor,
        divisor: float,
        compiled: bool,
    ) -> torch.Tensor:
        if compiled and not ctx.needs_input_grad[1]:
            result = _compiled(current, target, cum_prob, divisor)
            if result is not None:
                loss, grad_current = result
                ctx.save_for_backward(grad_current, None)
                return loss
        delta = target.unsqueeze(-2) - current.unsqueeze(-1)
        clipped = delta.clamp(-1.0, 1.0)
        # w * c = tau * c + (1 - 2 tau) * min(c, 0), since c has the sign of d.
        weighted = clipped.clamp_max(0.0).mul_(1.0 - 2.0 * cum_prob).addcmul_(clipped, cum_prob)
        half_huber = clipped.mul_(-0.5).add_(delta)  # d - c/2; huber = c * (d - c/2)
        # A product then a (pairwise) sum: a plain dot product over millions of float32
        # values loses about 6 digits; this keeps the value as exact as sb3-contrib's.
        loss = half_huber.mul_(weighted).sum() / divisor
        del delta, clipped, half_huber
        grad_current = weighted.sum(dim=-1).mul_(-1.0 / divisor)
        grad_target = None
        if ctx.needs_input_grad[1]:
            # Sum over the axes the target was broadcast along, back to its own shape.
            grad_target = weighted.sum_to_size(target.unsqueeze(-2).shape).squeeze(-2)
            grad_target = grad_target.mul_(1.0 / divisor)
        ctx.save_for_backward(grad_current, grad_target)
        return loss

    @staticmethod
    def backward(  # type: ignore[override]
        ctx: torch.autograd.function.FunctionCtx, grad_loss: torch.Tensor
    ) -> tuple[torch.Tensor | None, ...]:
        grad_current, grad_target = ctx.saved_tensors  # type: ignore[attr-defined]
        return (
            grad_loss * grad_current,
            None if grad_target is None else grad_loss * grad_target,
            None,
            None,
            None,
        )


def quantile_huber_loss(
    current_quantiles: torch.Tensor,
    target_quantiles: torch.Tensor,
    cum_prob: torch.Tensor | None = None,
    sum_over_quantiles: bool = True,
    compiled: bool = False,
) -> torch.Tensor:
    """Drop-in for ``sb3_contrib.common.utils.quantile_huber_loss`` (same arguments, shapes
    and reductions; ``cum_prob`` given is not differentiated). ``compiled`` uses the
    ``torch.compile``-d kernel when the target needs no gradient."""
    if current_quantiles.ndim != target_quantiles.ndim:
        raise ValueError(
            f"current_quantiles has {current_quantiles.ndim} dims, "
            f"target_quantiles {target_quantiles.ndim}; they must match"
        )
    if current_quantiles.ndim not in (2, 3):
        raise ValueError(f"current_quantiles must have 2 or 3 dims, not {current_quantiles.ndim}")
    if current_quantiles.shape[0] != target_quantiles.shape[0]:
        raise ValueError("current_quantiles and target_quantiles differ in batch size")
    n_quantiles = current_quantiles.shape[-1]
    if cum_prob is None:
        like = {"device": current_quantiles.device, "dtype": current_quantiles.dtype}
        cum_prob = (torch.arange(n_quantiles, **like) + 0.5) / n_quantiles
        cum_prob = cum_prob.view(*([1] * (current_quantiles.ndim - 1)), -1, 1)
    pairs = current_quantiles.shape[:-1].numel() * n_quantiles * target_quantiles.shape[-1]
    divisor = float(pairs // n_quantiles if sum_over_quantiles else pairs)
    # Contiguous inputs: the pairwise tensor takes its layout from them, and its reductions
    # over the last axis are several times slower on a permuted layout.
    return _QuantileHuberLoss.apply(
        current_quantiles.contiguous(),
        target_quantiles.contiguous(),
        cum_prob.detach(),
        divisor,
        compiled,
    )
