"""The quantile Huber loss of QR-DQN / TQC with its gradient computed in the forward pass.

sb3-contrib's ``quantile_huber_loss`` builds the loss from a dozen elementwise tensor
operations over the pairwise-difference tensor (batch x critics x quantiles x target
quantiles: 256 x 5 x 25 x 115 = 3.7 M values for the paper's TQC), and autograd replays about
as many to differentiate it. On a CPU those passes, not the 3x512 networks, took about half of
each TQC gradient step. The loss has a closed-form gradient, so this module computes value
and gradient together in a few in-place passes and hands autograd only the small result.

Same mathematics as sb3-contrib (it is tested against it, values and gradients), summed in
another order, so results agree to float32 rounding, not bit for bit.

With ``d = target - current`` (pairwise), ``c = clip(d, -1, 1)`` and the quantile weight
``w = |tau - 1{d < 0}|``: ``huber(d) = c * (d - c / 2)``, the loss is the mean (or the sum
over current quantiles, then the mean) of ``w * huber(d)``, and its derivative with respect
to ``d`` is ``w * c``.
"""

from __future__ import annotations

import torch


def loss_and_grad(
    current: torch.Tensor,
    target: torch.Tensor,
    cum_prob: torch.Tensor,
    divisor: float,
    with_target_grad: bool = False,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor | None]:
    """The loss (the weighted Huber terms summed, over ``divisor``) and its gradients with
    respect to ``current`` and (if ``with_target_grad``) ``target``, in a few passes over the
    pairwise tensor. Contiguous inputs; ``cum_prob`` broadcasts like ``current.unsqueeze(-1)``.
    No autograd involved: ``torch.compile`` of it is one inference graph."""
    delta = target.unsqueeze(-2) - current.unsqueeze(-1)
    clipped = delta.clamp(-1.0, 1.0)
    # w * c = tau * c + (1 - 2 tau) * min(c, 0), since c has the sign of d.
    weighted = clipped.clamp_max(0.0).mul_(1.0 - 2.0 * cum_prob).addcmul_(clipped, cum_prob)
    half_huber = clipped.mul_(-0.5).add_(delta)  # d - c/2; huber = c * (d - c/2)
    # Products, summed per row of target quantiles, then the rows (pairwise): a plain dot
    # product over millions of float32 values loses about 6 digits; this keeps the value as
    # exact as sb3-contrib's. Compiled, the row sums share one loop with the gradient's
    # (one pass over the pairwise tensor, not two).
    loss = half_huber.mul_(weighted).sum(dim=-1).sum() / divisor
    del delta, clipped, half_huber
    grad_current = weighted.sum(dim=-1).mul_(-1.0 / divisor)
    grad_target = None
    if with_target_grad:
        # Sum over the axes the target was broadcast along, back to its own shape.
        grad_target = weighted.sum_to_size(target.unsqueeze(-2).shape).squeeze(-2)
        grad_target = grad_target.mul_(1.0 / divisor)
    return loss, grad_current, grad_target


class _QuantileHuberLoss(torch.autograd.Function):
    @staticmethod
    def forward(  # type: ignore[override]
        ctx: torch.autograd.function.FunctionCtx,
        current: torch.Tensor,
        target: torch.Tensor,
        cum_prob: torch.Tensor,
        divisor: float,
    ) -> torch.Tensor:
        loss, grad_current, grad_target = loss_and_grad(
            current, target, cum_prob, divisor, with_target_grad=ctx.needs_input_grad[1]
        )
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
        )


def cum_prob_and_divisor(
    current_quantiles: torch.Tensor, target_quantiles: torch.Tensor, sum_over_quantiles: bool
) -> tuple[torch.Tensor, float]:
    """sb3-contrib's quantile midpoints ``tau``, shaped to broadcast over the pairwise tensor,
    and the number the summed loss is divided by (its ``mean``'s count)."""
    n_quantiles = current_quantiles.shape[-1]
    like = {"device": current_quantiles.device, "dtype": current_quantiles.dtype}
    cum_prob = (torch.arange(n_quantiles, **like) + 0.5) / n_quantiles
    cum_prob = cum_prob.view(*([1] * (current_quantiles.ndim - 1)), -1, 1)
    pairs = current_quantiles.shape[:-1].numel() * n_quantiles * target_quantiles.shape[-1]
    return cum_prob, float(pairs // n_quantiles if sum_over_quantiles else pairs)


def quantile_huber_loss(
    current_quantiles: torch.Tensor,
    target_quantiles: torch.Tensor,
    cum_prob: torch.Tensor | None = None,
    sum_over_quantiles: bool = True,
) -> torch.Tensor:
    """Drop-in for ``sb3_contrib.common.utils.quantile_huber_loss`` (same arguments, shapes
    and reductions; ``cum_prob`` given is not differentiated)."""
    if current_quantiles.ndim != target_quantiles.ndim:
        raise ValueError(
            f"current_quantiles has {current_quantiles.ndim} dims, "
            f"target_quantiles {target_quantiles.ndim}; they must match"
        )
    if current_quantiles.ndim not in (2, 3):
        raise ValueError(f"current_quantiles must have 2 or 3 dims, not {current_quantiles.ndim}")
    if current_quantiles.shape[0] != target_quantiles.shape[0]:
        raise ValueError("current_quantiles and target_quantiles differ in batch size")
    midpoints, divisor = cum_prob_and_divisor(
        current_quantiles, target_quantiles, sum_over_quantiles
    )
    if cum_prob is None:
        cum_prob = midpoints
    # Contiguous inputs: the pairwise tensor takes its layout from them, and its reductions
    # over the last axis are several times slower on a permuted layout.
    return _QuantileHuberLoss.apply(
        current_quantiles.contiguous(), target_quantiles.contiguous(), cum_prob.detach(), divisor
    )
