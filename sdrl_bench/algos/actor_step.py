"""TQC's actor sample and actor update written out, for an actor of oneDNN ReLU MLPs.

With oneDNN products (``matmul="onednn"``) the critic update needs no autograd graph
(``critic_loss.CriticLoss.value_and_grads``); this module does the same for the actor, whose
update otherwise ran about forty small autograd nodes (the squashed Gaussian's elementwise
operations, the critics' input gradient, the heads and the hidden layers) around its products.

sb3's actor: ``latent = MLP(obs)`` (``Linear, ReLU`` repeated), ``mean = mu(latent)``,
``log_std = clamp(log_std_head(latent), LOG_STD_MIN, LOG_STD_MAX)``, ``s = exp(log_std)``,
``g = mean + eps * s`` (``eps`` one standard-normal draw), ``a = tanh(g)`` and
``log pi = sum_j [-(g - mean)^2 / (2 s^2) - log s - log sqrt(2 pi)] - sum_j log(1 - a^2 + 1e-6)``.
TQC's actor loss is ``L = mean_b(alpha log pi_b - q_b)``, ``q_b`` the mean over critics and
quantiles at ``(obs_b, a_b)``. Its gradient, with ``k = alpha / B``:

- ``dL/da = dL/da|critics + k * 2 a / (1 - a^2 + 1e-6)``;
- ``dL/dg = dL/da * (1 - a^2) - k * (g - mean) / s^2``;
- ``dL/dmean = dL/dg + k * (g - mean) / s^2``;
- ``dL/ds = dL/dg * eps + k * ((g - mean)^2 / s^3 - 1 / s)``, and
  ``dL/dlog_std = dL/ds * s`` where the clamp passed its input (torch's ``clamp`` backward);

then the heads' and the hidden layers' backward (``onednn_mlp.backward``). Each term is formed
as autograd forms it from sb3's formulas (the same operations in the same order, ``tanh``'s
through its own backward kernel), so sample, loss and gradients equal autograd's bit for bit
(``tests/algos/test_actor_step.py``; the equivalence tests hold the whole step to stock
sb3-contrib's). With ``1 - a*a`` in place of ``tanh_backward`` a third of the gradients
differed in the last bit, and Adam's sign-like first steps grew that to 1e-5 in the losses
within 20 steps at the authors' size.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
from sb3_contrib.tqc.policies import LOG_STD_MAX, LOG_STD_MIN, Actor

from sdrl_bench.algos import onednn_mlp
from sdrl_bench.algos.critic_ensemble import StackedCritic

LOG_SQRT_2PI = math.log(math.sqrt(2 * math.pi))
TANH_EPS = 1e-6
"""sb3's ``SquashedDiagGaussianDistribution`` epsilon."""


def relu_mlp(net: torch.nn.Sequential) -> bool:
    """Whether ``net`` is ``Linear, ReLU`` repeated (SB3's ``create_mlp`` hidden layers)."""
    kinds = [type(m) for m in net]
    return len(kinds) > 0 and kinds == [torch.nn.Linear, torch.nn.ReLU] * (len(kinds) // 2)


@dataclass
class Sample:
    """One batch's sample and what the actor update needs of its forward pass."""

    action: torch.Tensor
    log_prob: torch.Tensor
    """(B,)"""
    latent: onednn_mlp.Activations
    heads: onednn_mlp.Activations
    hidden_stacks: list[torch.Tensor]
    head_stacks: list[torch.Tensor]
    """The weights the sample was drawn with (the backward runs through the same ones)."""
    eps: torch.Tensor
    std: torch.Tensor
    centred: torch.Tensor
    """``g - mean``, as sb3 computes it."""
    log_std_passed: torch.Tensor
    """Where the clamp of the raw log-std passed its input (its gradient flows)."""


def squashed_gaussian(
    mean: torch.Tensor, raw_log_std: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """sb3's squashed Gaussian from the heads' outputs, one standard-normal draw:
    ``(action, log_prob (B,), eps, std, g - mean)``, differentiable if its inputs are (sb3's
    formulas, without building and validating a ``torch.distributions`` object twice a step)."""
    log_std = torch.clamp(raw_log_std, LOG_STD_MIN, LOG_STD_MAX)
    std = log_std.exp()  # sb3 multiplies by ones_like(mean) first: the same values
    eps = torch.empty_like(mean).normal_()
    gaussian = mean + eps * std
    action = torch.tanh(gaussian)
    # Normal(mean, std).log_prob(gaussian), summed over action dims, minus the tanh term.
    centred = gaussian - mean
    log_prob = -(centred**2) / (2 * std**2) - std.log() - LOG_SQRT_2PI
    log_prob = log_prob.sum(dim=1) - torch.log(1 - action**2 + TANH_EPS).sum(dim=1)
    return action, log_prob, eps, std, centred


def hidden_linears(actor: Actor) -> list[torch.nn.Linear]:
    """The actor's hidden ``Linear`` layers, in order."""
    return [m for m in actor.latent_pi if isinstance(m, torch.nn.Linear)]


def hidden_stacks(actor: Actor, detach: bool = True) -> list[torch.Tensor]:
    """The actor's hidden layers as a one-member ``onednn_mlp`` ensemble's stacks."""
    return [
        _maybe_detached(t, detach).unsqueeze(0)
        for m in hidden_linears(actor)
        for t in (m.weight, m.bias)
    ]


def head_stacks(actor: Actor, detach: bool = True) -> list[torch.Tensor]:
    """Both heads (``mu``, then ``log_std``) as one layer of a one-member ensemble: one
    product gives ``[mean, raw log_std]``."""
    mu, log_std = actor.mu, actor.log_std
    return [
        torch.cat([_maybe_detached(mu.weight, detach), _maybe_detached(log_std.weight, detach)])
        .unsqueeze(0),
        torch.cat([_maybe_detached(mu.bias, detach), _maybe_detached(log_std.bias, detach)])
        .unsqueeze(0),
    ]  # fmt: skip


def _maybe_detached(tensor: torch.Tensor, detach: bool) -> torch.Tensor:
    return tensor.detach() if detach else tensor


class WrittenOutActor:
    """The sample and the actor update of one sb3 ``Actor`` whose hidden layers are
    ``relu_mlp`` (check first), through oneDNN, with no autograd graph."""

    def __init__(self, actor: Actor) -> None:
        self.actor = actor
        self.linears = hidden_linears(actor)

    @torch.no_grad()
    def sample(self, obs: torch.Tensor) -> Sample:
        """sb3's ``action_log_prob(obs)`` (the same single standard-normal draw)."""
        hidden_w, head_w = hidden_stacks(self.actor), head_stacks(self.actor)
        latent, hidden = onednn_mlp.forward(obs.flatten(1).float(), hidden_w, relu_last=True)
        out, heads = onednn_mlp.forward(latent[:, 0], head_w)
        mean, raw_log_std = out[:, 0].chunk(2, dim=1)
        action, log_prob, eps, std, centred = squashed_gaussian(mean, raw_log_std)
        passed = (raw_log_std >= LOG_STD_MIN) & (raw_log_std <= LOG_STD_MAX)
        return Sample(action, log_prob, hidden, heads, hidden_w, head_w, eps, std, centred, passed)

    @torch.no_grad()
    def loss_and_grads(
        self,
        sample: Sample,
        critic: StackedCritic,
        critic_tensors: list[torch.Tensor],
        obs: torch.Tensor,
        ent_coef: torch.Tensor,
    ) -> tuple[torch.Tensor, dict[torch.nn.Parameter, torch.Tensor]]:
        """TQC's actor loss through the critics (``critic_tensors``, the updated stacks) and
        its gradient with respect to each actor parameter."""
        action = sample.action
        x = critic.inputs(obs, action)
        eps = critic.layer_norm_eps
        current, members = onednn_mlp.forward(x, critic_tensors, norm_eps=eps)
        batch = action.shape[0]
        q = current.mean(dim=2).mean(dim=1, keepdim=True)
        loss = (ent_coef * sample.log_prob.reshape(-1, 1) - q).mean()

        grad_q = torch.full_like(current, -1.0 / current[0].numel() / batch)
        grad_x, _ = onednn_mlp.backward(
            grad_q, members, critic_tensors, need_x=True, need_stacks=False, norm_eps=eps
        )
        assert grad_x is not None
        # The gradient, each term as autograd forms it from sb3's formulas (the same
        # operations in the same order, so the same rounding; see the module docstring).
        k = ent_coef / batch  # d L / d log pi_b
        squash = 1 - action**2
        grad_a = grad_x[:, -action.shape[1] :] + (k / (squash + TANH_EPS)) * (2 * action)
        std, centred = sample.std, sample.centred
        denom = 2 * std**2
        grad_centred = -(k / denom) * (2 * centred)
        # tanh through its own backward kernel: ``grad_a * (1 - a * a)`` rounds differently.
        grad_g = torch.ops.aten.tanh_backward(grad_a, action) + grad_centred
        grad_mean = grad_g + -grad_centred
        numer = -(centred**2)
        from_denom = (-k * ((numer / denom) / denom)) * 2 * (2 * std)
        grad_std = (-k / std + from_denom) + grad_g * sample.eps
        grad_log_std = (grad_std * std) * sample.log_std_passed
        grad_heads = torch.cat([grad_mean, grad_log_std], dim=1).unsqueeze(1)
        grad_latent, head_grads = onednn_mlp.backward(
            grad_heads, sample.heads, sample.head_stacks, need_x=True
        )
        assert grad_latent is not None and head_grads is not None
        _, hidden_grads = onednn_mlp.backward(
            grad_latent.unsqueeze(1),
            sample.latent,
            sample.hidden_stacks,
            relu_last=True,
            need_x=False,
        )
        assert hidden_grads is not None
        grads: dict[torch.nn.Parameter, torch.Tensor] = {}
        for i, linear in enumerate(self.linears):
            grads[linear.weight] = hidden_grads[2 * i][0]
            grads[linear.bias] = hidden_grads[2 * i + 1][0]
        n_act = action.shape[1]
        mu, log_std = self.actor.mu, self.actor.log_std
        grads[mu.weight], grads[log_std.weight] = head_grads[0][0].split(n_act)
        grads[mu.bias], grads[log_std.bias] = head_grads[1][0].split(n_act)
        return loss, grads
