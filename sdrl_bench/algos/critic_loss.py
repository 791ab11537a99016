"""TQC's two losses as functions of the stacked critic weights, eager or compiled.

``critic_loss`` runs the stacked ensemble (``critic_ensemble``) on the replayed state-action
pairs and scores it with sb3-contrib's own ``quantile_huber_loss`` against the truncated
target; ``actor_objective`` is sb3-contrib's actor objective through the (detached) critics.
``CriticLoss`` runs the critic loss through ``torch.compile`` (inductor fuses the bias adds, ReLUs,
the pairwise Huber terms and their backward into a few loops around the matrix products, which
stay MKL's), or, with ``compiled=False`` or when compilation fails (no C++ compiler, say: the
run's provenance records it as ``critic_loss``), eagerly with the fused quantile loss of
``quantile_loss``. Both are
sb3-contrib's mathematics; they differ from it and from each other in float32 rounding only.
Compiling takes a few seconds per learner shape and process (less once inductor's on-disk
cache holds the kernels). The actor loss stays eager: compiled, its gradient with respect to
the actions made the whole step slower (``docs/performance-history.md``).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from typing import Any

import torch
from sb3_contrib.common.utils import quantile_huber_loss as sb3_quantile_huber_loss

from sdrl_bench.algos import onednn_mlp, quantile_loss
from sdrl_bench.algos.critic_ensemble import StackedCritic
from sdrl_bench.algos.quantile_loss import quantile_huber_loss as fused_quantile_huber_loss

log = logging.getLogger(__name__)

RECOMPILE_LIMIT = 64
"""Learner shapes one process may compile the loss for. torch.compile caches per function,
and past its limit (8 by default) dynamo runs the function eagerly without a word: a process
that builds many learners (a test suite, a notebook) would change arithmetic silently. Here the
limit is raised, and reaching it is an error that ``CriticLoss`` records (``critic_loss``)."""


def _dynamo_limits() -> Any:
    import torch._dynamo

    return torch._dynamo.config.patch(
        recompile_limit=RECOMPILE_LIMIT, fail_on_recompile_limit_hit=True
    )


LossFn = Callable[..., torch.Tensor]


def critic_loss(
    critic: StackedCritic,
    tensors: list[torch.Tensor],
    obs: torch.Tensor,
    actions: torch.Tensor,
    target_quantiles: torch.Tensor,
    loss: LossFn = sb3_quantile_huber_loss,
) -> torch.Tensor:
    """sb3-contrib's TQC critic loss: the quantile Huber loss of ``critic(obs, actions)``
    (computed with the stacks ``tensors``) against ``target_quantiles`` (B, 1, N_target),
    averaged over every pair, not summed over quantiles."""
    current = critic.forward(obs, actions, tensors)
    return loss(current, target_quantiles, sum_over_quantiles=False)


def actor_objective(
    critic: StackedCritic,
    tensors: list[torch.Tensor],
    obs: torch.Tensor,
    actions_pi: torch.Tensor,
    log_prob: torch.Tensor,
    ent_coef: torch.Tensor,
) -> torch.Tensor:
    """sb3-contrib's TQC actor loss, ``mean(alpha log pi - mean over critics and quantiles of
    Z(s, pi(s)))``; pass detached ``tensors`` so only the actor's inputs get gradients."""
    q = critic.forward(obs, actions_pi, tensors).mean(dim=2).mean(dim=1, keepdim=True)
    return (ent_coef * log_prob - q).mean()


class CriticLoss:
    """``critic_loss`` for one stacked critic, compiled unless ``compiled`` is False or
    compilation fails (then eager, with the fused quantile loss).

    With the critic's products through oneDNN (``critic.products == "onednn"``),
    ``value_and_grads`` writes the update out: the ensemble's forward and backward eagerly
    through oneDNN (``onednn_mlp``), and only the quantile loss with its gradient compiled.
    oneDNN's products inside a compiled graph (as ``torch.library`` custom ops) had made the
    step slower (51-56 against 62-64 gradient steps/s at the default size on a Zen 5); the
    written-out update against autograd through the same products, measured in one process
    (16 alternating blocks, Zen 5): 1.05-1.08 times the gradient steps/s on one thread and
    1.10 on two at the default size.
    """

    def __init__(self, critic: StackedCritic, compiled: bool) -> None:
        self.ensemble = critic
        self.compiled = compiled
        self._compiled_fn: LossFn | None = None
        self.written_out = critic.products == "onednn"
        """oneDNN critics: ``value_and_grads`` needs no autograd."""
        self._compiled_loss_and_grad: LossFn | None = None
        self.calls = 0
        """Loss evaluations so far (gradient steps of this process)."""
        self.compile_failure: str | None = None
        """Why, and at which call, compilation failed and the loss went eager (its rounding
        differs, so the run's results record it: ``provenance.learner.critic_loss``)."""

    @property
    def path(self) -> str:
        """``compiled``, ``eager`` or ``eager after <why>``: what the run's provenance says."""
        if self.compile_failure is not None:
            return f"eager after {self.compile_failure}"
        return "compiled" if self.compiled else "eager"

    def _compile_failed(self, err: Exception) -> None:
        # inductor reports a missing toolchain in many ways: any error of the compiler.
        self.compile_failure = f"torch.compile failed at call {self.calls} ({type(err).__name__})"
        log.warning("TQC: %s: %s; running eager from here", self.compile_failure, err)
        self.compiled = False

    def value_and_grads(
        self,
        tensors: list[torch.Tensor],
        obs: torch.Tensor,
        actions: torch.Tensor,
        target_quantiles: torch.Tensor,
    ) -> tuple[torch.Tensor, list[torch.Tensor]]:
        """The loss (detached) and its gradients with respect to ``tensors`` (the stacks).

        With oneDNN critics the whole computation is written out, with no autograd graph: the
        ensemble forward (``onednn_mlp.forward``, LayerNorms included), the loss and its
        gradient with respect to the quantiles in one pass (``quantile_loss.loss_and_grad``,
        compiled as one inference graph), and the ensemble's backward
        (``onednn_mlp.backward``). Otherwise autograd differentiates ``__call__``."""
        if not self.written_out:
            leaves = [t.detach().requires_grad_() for t in tensors]
            loss = self(leaves, obs, actions, target_quantiles)
            return loss.detach(), list(torch.autograd.grad(loss, leaves))
        with torch.no_grad():
            x = self.ensemble.inputs(obs, actions)
            eps = self.ensemble.layer_norm_eps
            current, members = onednn_mlp.forward(x, tensors, norm_eps=eps)
            loss, grad_current = self._loss_and_grad(current, target_quantiles.contiguous())
            _, grads = onednn_mlp.backward(grad_current, members, tensors, norm_eps=eps)
        assert grads is not None
        return loss, grads

    def _loss_and_grad(
        self, current: torch.Tensor, target_quantiles: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """sb3-contrib's loss (mean over all pairs) and its gradient with respect to
        ``current``, compiled unless compilation is off or fails."""
        cum_prob, divisor = quantile_loss.cum_prob_and_divisor(
            current, target_quantiles, sum_over_quantiles=False
        )
        self.calls += 1
        if self.compiled:
            if self._compiled_loss_and_grad is None:
                self._compiled_loss_and_grad = torch.compile(
                    quantile_loss.loss_and_grad, dynamic=False
                )
            try:
                with _dynamo_limits():
                    loss, grad, _ = self._compiled_loss_and_grad(
                        current, target_quantiles, cum_prob, divisor
                    )
                return loss, grad
            except Exception as err:
                self._compile_failed(err)
        loss, grad, _ = quantile_loss.loss_and_grad(current, target_quantiles, cum_prob, divisor)
        return loss, grad

    def __call__(
        self,
        tensors: list[torch.Tensor],
        obs: torch.Tensor,
        actions: torch.Tensor,
        target_quantiles: torch.Tensor,
    ) -> torch.Tensor:
        self.calls += 1
        if self.compiled:
            if self._compiled_fn is None:
                self._compiled_fn = torch.compile(critic_loss, dynamic=False)
            try:
                with _dynamo_limits():
                    return self._compiled_fn(self.ensemble, tensors, obs, actions, target_quantiles)
            except Exception as err:
                self._compile_failed(err)
        return critic_loss(
            self.ensemble, tensors, obs, actions, target_quantiles, fused_quantile_huber_loss
        )
