"""TQC's critic ensemble as stacked weights: one batched matrix product per layer for all critics.

sb3-contrib's ``Critic`` runs its ``n_critics`` MLPs one after the other (a Python loop, three
small kernels per layer per critic). ``StackedCritic`` keeps the very same parameters in
stacked storage, ``(n_critics, out, in)`` per layer inside one flat buffer (``flat_params``),
and rebinds each critic's ``nn.Linear`` weight and bias as a view into it. The modules and
their ``state_dict`` (so the saved format) stay exactly sb3-contrib's, while the gradient step
runs one ``addmm`` for the shared first layer and one ``baddbmm`` per further layer.
"""

from __future__ import annotations

import torch
from sb3_contrib.tqc.policies import Critic
from torch import nn

from sdrl_bench.algos.flat_params import FlatParams


def _linear_layers(critic: Critic) -> list[list[nn.Linear]]:
    """``layers[l][c]``: layer ``l`` of critic ``c``."""
    nets = [getattr(critic, f"qf{i}") for i in range(critic.n_critics)]
    per_net = [[m for m in net if isinstance(m, nn.Linear)] for net in nets]
    return [list(layer) for layer in zip(*per_net, strict=True)]


def unsupported_reason(critic: Critic) -> str | None:
    """Why ``StackedCritic`` cannot stand in for this critic, or None if it can."""
    if critic.share_features_extractor:
        return "share_features_extractor=True"
    if type(critic.features_extractor).__name__ != "FlattenExtractor":
        return f"features extractor {type(critic.features_extractor).__name__} (only Flatten)"
    for i in range(critic.n_critics):
        for module in getattr(critic, f"qf{i}"):
            if not isinstance(module, nn.Linear | nn.ReLU):
                return f"critic layer {type(module).__name__} (only Linear and ReLU)"
    return None


class StackedCritic:
    """Stacked view of one sb3-contrib ``Critic`` (current or target), over a ``FlatParams``.

    The flat buffer holds, per layer ``l``, every critic's weight then every critic's bias, so
    ``weights[l]`` is a ``(C, out, in)`` and ``biases[l]`` a ``(C, out)`` view of it, and critic
    ``c``'s ``nn.Linear`` at layer ``l`` holds ``weights[l][c]`` and ``biases[l][c]``. An
    in-place update of the buffer is an update of the modules.
    """

    def __init__(self, critic: Critic) -> None:
        reason = unsupported_reason(critic)
        if reason is not None:
            raise ValueError(f"StackedCritic does not support {reason}")
        self.critic = critic
        self.n_critics = critic.n_critics
        layers = _linear_layers(critic)
        slots: list[tuple[nn.Module, str]] = []
        for layer in layers:
            slots += [(m, "weight") for m in layer] + [(m, "bias") for m in layer]
        self.params = FlatParams(slots)
        c = self.n_critics
        self.tensors: list[torch.Tensor] = []
        """The stacks, weight then bias per layer (views into ``params.flat``)."""
        for index, layer in enumerate(layers):
            first = 2 * c * index
            out_features, in_features = layer[0].weight.shape
            self.tensors.append(self.params.span(first, c).view(c, out_features, in_features))
            self.tensors.append(self.params.span(first + c, c).view(c, out_features))

    def is_bound(self) -> bool:
        return self.params.is_bound()

    def forward(
        self,
        obs: torch.Tensor,
        action: torch.Tensor,
        tensors: list[torch.Tensor] | None = None,
    ) -> torch.Tensor:
        """Quantiles ``(B, C, N)``, the same as ``Critic.forward(obs, action)``.

        ``tensors`` replaces the stacks (e.g. leaves that require grad, or ``detach``-ed ones so
        that a backward pass computes the gradient with respect to the inputs only)."""
        stacks = self.tensors if tensors is None else tensors
        weights, biases = stacks[0::2], stacks[1::2]
        x = torch.cat([obs.flatten(1), action], dim=1)
        c, hidden, n_in = weights[0].shape
        # Feature-major layout, (C, features, B): every product below reads the weights in
        # their own (out, in) layout and writes contiguous activations, so no operand needs a
        # transposed copy. Layer 0 reads the same input for every critic: one product.
        h = torch.addmm(biases[0].reshape(-1, 1), weights[0].reshape(c * hidden, n_in), x.t())
        h = h.view(c, hidden, x.shape[0]).relu()  # not in place: a view of addmm's output
        last = len(weights) - 2
        for index, (weight, bias) in enumerate(zip(weights[1:], biases[1:], strict=True)):
            h = torch.baddbmm(bias.unsqueeze(-1), weight, h)
            if index < last:  # in place: a product's backward needs its inputs, not its output
                h = h.relu_()
        return h.permute(2, 0, 1)


def polyak_update_(target: StackedCritic, source: StackedCritic, tau: float) -> None:
    """``target = (1 - tau) target + tau source``, in place, with SB3's ``polyak_update`` ops,
    over the whole flat buffer at once."""
    with torch.no_grad():
        target.params.flat.mul_(1 - tau)
        torch.add(target.params.flat, source.params.flat, alpha=tau, out=target.params.flat)
