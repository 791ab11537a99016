"""TQC's critic ensemble as stacked weights: one batched matrix product per layer for all critics.

sb3-contrib's ``Critic`` runs its ``n_critics`` MLPs one after the other (a Python loop, three
small kernels per layer per critic). ``StackedCritic`` keeps the very same parameters in
stacked storage, ``(n_critics, out, in)`` per layer inside one flat buffer (``flat_params``),
and rebinds each critic's ``nn.Linear`` weight and bias as a view into it. The modules and
their ``state_dict`` (so the saved format) stay exactly sb3-contrib's, while the gradient step
runs one ``addmm`` for the shared first layer and one ``baddbmm`` per further layer. Critics
with a ``LayerNorm`` after each hidden ``Linear`` (``layer_norm.LayerNormCritic``) stack its
weight and bias the same way and normalise all critics' features at once.
"""

from __future__ import annotations

import torch
import torch.nn.functional as functional
from sb3_contrib.tqc.policies import Critic
from torch import nn

from sdrl_bench.algos import onednn_mlp
from sdrl_bench.algos.flat_params import FlatParams


def _blocks(net: nn.Sequential) -> list[tuple[nn.Linear, nn.LayerNorm | None]]:
    """``net``'s layers as (``Linear``, the ``LayerNorm`` right after it or None)."""
    blocks: list[tuple[nn.Linear, nn.LayerNorm | None]] = []
    for module in net:
        if isinstance(module, nn.Linear):
            blocks.append((module, None))
        elif isinstance(module, nn.LayerNorm):
            blocks[-1] = (blocks[-1][0], module)
    return blocks


def _layers(critic: Critic) -> list[list[tuple[nn.Linear, nn.LayerNorm | None]]]:
    """``layers[l][c]``: layer ``l`` of critic ``c``, as (``Linear``, ``LayerNorm`` or None)."""
    per_net = [_blocks(getattr(critic, f"qf{i}")) for i in range(critic.n_critics)]
    return [list(layer) for layer in zip(*per_net, strict=True)]


def _layer_norm_reason(net: nn.Sequential) -> str | None:
    """Why a ``LayerNorm`` in ``net`` is not one the stacked step computes, or None."""
    modules = list(net)
    for index, module in enumerate(modules):
        if not isinstance(module, nn.LayerNorm):
            continue
        previous = modules[index - 1] if index > 0 else None
        if not isinstance(previous, nn.Linear) or index == len(modules) - 1:
            return "a LayerNorm that does not follow a hidden Linear layer"
        if not module.elementwise_affine or module.bias is None:
            return "a LayerNorm without an elementwise weight and bias"
        if module.normalized_shape != (previous.out_features,):
            return "a LayerNorm over other than its layer's features"
    return None


def unsupported_reason(critic: Critic) -> str | None:
    """Why ``StackedCritic`` cannot stand in for this critic, or None if it can."""
    if critic.share_features_extractor:
        return "share_features_extractor=True"
    if type(critic.features_extractor).__name__ != "FlattenExtractor":
        return f"features extractor {type(critic.features_extractor).__name__} (only Flatten)"
    patterns = set()
    for i in range(critic.n_critics):
        net = getattr(critic, f"qf{i}")
        for module in net:
            if not isinstance(module, nn.Linear | nn.ReLU | nn.LayerNorm):
                return f"critic layer {type(module).__name__} (only Linear, LayerNorm and ReLU)"
        reason = _layer_norm_reason(net)
        if reason is not None:
            return reason
        patterns.add(tuple(type(m).__name__ for m in net))
    if len(patterns) > 1:
        return "critics with different layer patterns"
    for layer in _layers(critic):  # one epsilon per layer normalises all critics at once
        if len({norm.eps for _, norm in layer if norm is not None}) > 1:
            return "critics whose LayerNorms at one layer have different eps"
    return None


class StackedCritic:
    """Stacked view of one sb3-contrib ``Critic`` (current or target), over a ``FlatParams``.

    The flat buffer holds, per layer ``l``, every critic's weight then every critic's bias, so
    ``weights[l]`` is a ``(C, out, in)`` and ``biases[l]`` a ``(C, out)`` view of it, and critic
    ``c``'s ``nn.Linear`` at layer ``l`` holds ``weights[l][c]`` and ``biases[l][c]``. An
    in-place update of the buffer is an update of the modules.
    """

    def __init__(self, critic: Critic, products: str = "blas") -> None:
        reason = unsupported_reason(critic)
        if reason is not None:
            raise ValueError(f"StackedCritic does not support {reason}")
        self.critic = critic
        self.n_critics = critic.n_critics
        self.products = products
        """``"blas"``: batched torch products; ``"onednn"``: per-critic oneDNN layers
        (``onednn_mlp``)."""
        layers = _layers(critic)
        slots: list[tuple[nn.Module, str]] = []
        self.norm_eps: list[float | None] = []
        """Per layer, its ``LayerNorm``'s epsilon, or None for a layer without one."""
        for layer in layers:
            linears = [linear for linear, _ in layer]
            slots += [(m, "weight") for m in linears] + [(m, "bias") for m in linears]
            norms = [norm for _, norm in layer]
            if norms[0] is None:
                self.norm_eps.append(None)
                continue
            slots += [(m, "weight") for m in norms] + [(m, "bias") for m in norms]  # type: ignore[misc]
            self.norm_eps.append(float(norms[0].eps))  # type: ignore[union-attr]
        self.params = FlatParams(slots)
        self.normalised = any(eps is not None for eps in self.norm_eps)
        """Whether the hidden layers carry LayerNorms (then ``forward`` runs batch-major)."""
        c = self.n_critics
        self.tensors: list[torch.Tensor] = []
        """The stacks in slot order: per layer weight, bias, then (if normalised) the
        ``LayerNorm``'s weight and bias (views into ``params.flat``)."""
        first = 0
        for layer, eps in zip(layers, self.norm_eps, strict=True):
            out_features, in_features = layer[0][0].weight.shape
            self.tensors.append(self.params.span(first, c).view(c, out_features, in_features))
            self.tensors.append(self.params.span(first + c, c).view(c, out_features))
            first += 2 * c
            if eps is not None:
                self.tensors.append(self.params.span(first, c).view(c, out_features))
                self.tensors.append(self.params.span(first + c, c).view(c, out_features))
                first += 2 * c

    def is_bound(self) -> bool:
        return self.params.is_bound()

    @property
    def layer_norm_eps(self) -> list[float | None] | None:
        """``norm_eps`` if the critics carry LayerNorms, else None (``onednn_mlp``'s form)."""
        return self.norm_eps if self.normalised else None

    @staticmethod
    def inputs(obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """The critics' input rows, ``[obs, action]`` (B, obs + action)."""
        return torch.cat([obs.flatten(1), action], dim=1)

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
        x = self.inputs(obs, action)
        if self.products == "onednn":
            return onednn_mlp.ensemble_mlp(x, stacks, norm_eps=self.layer_norm_eps)
        if self.normalised:
            return self._forward_batch_major(x, stacks)
        c, hidden, n_in = stacks[0].shape
        # Feature-major layout, (C, features, B): every product below reads the weights in
        # their own (out, in) layout and writes contiguous activations, so no operand needs a
        # transposed copy. Layer 0 reads the same input for every critic: one product.
        h = torch.addmm(stacks[1].reshape(-1, 1), stacks[0].reshape(c * hidden, n_in), x.t())
        h = h.view(c, hidden, x.shape[0]).relu()  # not in place: a view of addmm's output
        for at in range(2, len(stacks), 2):
            h = torch.baddbmm(stacks[at + 1].unsqueeze(-1), stacks[at], h)
            if at < len(stacks) - 2:
                h = h.relu_()  # in place: a product's backward needs its inputs, not its output
        return h.permute(2, 0, 1)

    def _forward_batch_major(self, x: torch.Tensor, stacks: list[torch.Tensor]) -> torch.Tensor:
        """``forward`` for critics with LayerNorms, in the batch-major layout ``(C, B, features)``:
        the normalisation then runs over the contiguous last dimension, where ATen's fused
        ``layer_norm`` kernel (and its backward) applies. Feature-major, it is a strided
        ``var_mean`` plus five elementwise ops, and the whole critic's forward and backward ran
        well over half as slow again (docs/performance.md). The weights are read transposed (a
        BLAS flag, no copy)."""
        c, hidden, n_in = stacks[0].shape
        h = torch.addmm(stacks[1].reshape(1, -1), x, stacks[0].reshape(c * hidden, n_in).t())
        h = h.view(x.shape[0], c, hidden).transpose(0, 1)
        at, last = 2, len(self.norm_eps) - 1
        for index, eps in enumerate(self.norm_eps):
            if index > 0:
                weight, bias = stacks[at], stacks[at + 1]
                at += 2
                h = torch.baddbmm(bias.unsqueeze(1), h, weight.transpose(1, 2))
                if index == last:
                    break
            if eps is not None:
                h = _layer_norm(h, stacks[at], stacks[at + 1], eps)
                at += 2
                h = h.relu_()  # in place: the affine output is not needed for its backward
            elif index == 0:
                h = h.relu()  # not in place: a view of addmm's output
            else:  # in place: a product's backward needs its inputs, not its output
                h = h.relu_()
        return h.transpose(0, 1)


def _layer_norm(
    h: torch.Tensor, weight: torch.Tensor, bias: torch.Tensor, eps: float
) -> torch.Tensor:
    """``nn.LayerNorm`` over the features of a batch-major ``(C, B, features)`` activation,
    with per-critic ``weight`` and ``bias`` ``(C, features)``: ATen's kernel normalises, the
    per-critic affine map follows."""
    normed = functional.layer_norm(h, (h.shape[-1],), eps=eps)
    return torch.addcmul(bias.unsqueeze(1), normed, weight.unsqueeze(1))


def polyak_update_(target: StackedCritic, source: StackedCritic, tau: float) -> None:
    """``target = (1 - tau) target + tau source``, in place, with SB3's ``polyak_update`` ops,
    over the whole flat buffer at once."""
    with torch.no_grad():
        target.params.flat.mul_(1 - tau)
        torch.add(target.params.flat, source.params.flat, alpha=tau, out=target.params.flat)
