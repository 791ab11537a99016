"""An ensemble of ReLU MLPs through oneDNN, forward and backward written out, one autograd node.

TQC's gradient step runs its critics three times (target, critic update, actor update) and its
actor twice, all small ReLU MLPs at batch 256. With a layer per autograd node, the step's
eager bookkeeping (a node, a saved-tensor set and a gradient slot per layer, ReLU and slice)
added up to a large share of its cost around the products. Here an ensemble of ``C`` MLPs on
one input, member ``c``'s layer ``l`` being a weight ``(out, in)`` and a bias ``(out,)`` (and,
for critics with LayerNorms, the norm's weight and bias after the hidden layers' product),
each the ``c``-th slice of a stack, runs as:

- forward: per member and layer one oneDNN product with the bias (and the ReLU, without a
  LayerNorm) fused (``_linear_pointwise``'s post-op), ATen's ``native_layer_norm`` where
  there is one, the activations kept for the backward;
- backward (``backward``): per member and layer the ReLU mask, ``native_layer_norm_backward``,
  the weight gradient ``g^T h`` and bias gradient ``sum g`` if the stacks want them (the
  critic update), the input gradient ``g W`` if the layer below or the input wants it (the
  actor update asks for the input's only).

The critic update calls ``forward`` and ``backward`` directly with the loss gradient, no
autograd at all; elsewhere ``ensemble_mlp`` is one autograd node. The operations are those
autograd runs for ``matmul.linear``, ``F.layer_norm`` and ReLU layer by layer, in its order
(a shared input's gradients summed last member first), so the two agree bit for bit
(``tests/algos/test_onednn_mlp.py``).
"""

from __future__ import annotations

import torch

from sdrl_bench.algos import matmul

Layer = tuple[
    torch.Tensor, torch.Tensor | None, torch.Tensor | None, torch.Tensor | None, torch.Tensor
]
"""One layer's record: its input, then (with a LayerNorm) the product before it and the
norm's mean and reciprocal standard deviation, then its output (after the ReLU)."""
Activations = list[list[Layer]]
"""Per member, its layers' records."""


def _layers(
    stacks: list[torch.Tensor], norm_eps: list[float | None] | None
) -> list[tuple[list[torch.Tensor], float | None, int]]:
    """Per layer, its stacks unbound per member (weight, bias, then the LayerNorm's weight and
    bias if it has one), the norm's epsilon or None, and the index of its first stack."""
    eps_list = norm_eps if norm_eps is not None else [None] * (len(stacks) // 2)
    layers, at = [], 0
    for eps in eps_list:
        width = 2 if eps is None else 4
        layers.append(([s.unbind(0) for s in stacks[at : at + width]], eps, at))
        at += width
    if at != len(stacks):
        raise ValueError(f"{len(stacks)} stacks do not match the layers of norm_eps {norm_eps}")
    return layers  # type: ignore[return-value]


def forward(
    x: torch.Tensor,
    stacks: list[torch.Tensor],
    relu_last: bool = False,
    norm_eps: list[float | None] | None = None,
) -> tuple[torch.Tensor, Activations]:
    """``(B, C, out)`` and the activations: ReLU after every layer but the last (after the last
    too with ``relu_last``); where ``norm_eps`` gives a layer an epsilon, a LayerNorm (ATen's
    ``native_layer_norm``, with the member's weight and bias) between its product and ReLU."""
    layers = _layers(stacks, norm_eps)
    members: Activations = []
    for c in range(stacks[0].shape[0]):
        h, records = x, []
        for i, (per_member, eps, _) in enumerate(layers):
            relu = i < len(layers) - 1 or relu_last
            weight, bias = per_member[0][c], per_member[1][c]
            if eps is None:
                out = matmul.product(h, weight, bias, relu=relu)
                records.append((h, None, None, None, out))
            else:
                z = matmul.product(h, weight, bias)
                out, mean, rstd = torch.ops.aten.native_layer_norm(
                    z, [z.shape[-1]], per_member[2][c], per_member[3][c], eps
                )
                out = out.relu_() if relu else out
                records.append((h, z, mean, rstd, out))
            h = out
        members.append(records)
    last = [records[-1][-1] for records in members]
    return (last[0].unsqueeze(1) if len(last) == 1 else torch.stack(last, dim=1)), members


def backward(
    grad: torch.Tensor,
    members: Activations,
    stacks: list[torch.Tensor],
    relu_last: bool = False,
    need_x: bool = False,
    need_stacks: bool = True,
    norm_eps: list[float | None] | None = None,
) -> tuple[torch.Tensor | None, list[torch.Tensor] | None]:
    """The gradients with respect to ``x`` (if ``need_x``) and to the stacks (if
    ``need_stacks``, in ``stacks``' order and shapes) of a loss whose gradient with respect to
    ``forward``'s output is ``grad`` ``(B, C, out)``; the LayerNorms' through ATen's
    ``native_layer_norm_backward``, as autograd's."""
    layers = _layers(stacks, norm_eps)
    per_stack: list[list[torch.Tensor]] = [[] for _ in stacks]
    grad_x, input_grads = None, []
    for c, records in enumerate(members):
        g = grad[:, c]
        for i in reversed(range(len(layers))):
            per_member, eps, at = layers[i]
            h, z, mean, rstd, out = records[i]
            if i < len(layers) - 1 or relu_last:  # the ReLU's mask, from its output
                g = torch.ops.aten.threshold_backward(g, out, 0)
            if eps is not None:
                g, g_norm_w, g_norm_b = torch.ops.aten.native_layer_norm_backward(
                    g, z, [g.shape[-1]], mean, rstd, per_member[2][c], per_member[3][c],
                    [True, need_stacks, need_stacks],
                )  # fmt: skip
                if need_stacks:
                    per_stack[at + 2].append(g_norm_w)
                    per_stack[at + 3].append(g_norm_b)
            if need_stacks:
                per_stack[at].append(matmul.product(g.t(), h.t()))
                per_stack[at + 1].append(g.sum(0))
            if i == 0 and not need_x:
                break
            g = matmul.product(g, per_member[0][c].t())
        if need_x:
            input_grads.append(g)
    if need_x:  # summed as autograd accumulates a shared input's: the last member's first
        grad_x = input_grads[-1]
        for g in reversed(input_grads[:-1]):
            grad_x = grad_x + g
    if not need_stacks:
        return grad_x, None
    return grad_x, [torch.stack(grads) for grads in per_stack]


class _Ensemble(torch.autograd.Function):
    @staticmethod
    def forward(  # type: ignore[override]
        ctx: torch.autograd.function.FunctionCtx,
        x: torch.Tensor,
        relu_last: bool,
        norm_eps: list[float | None] | None,
        *stacks: torch.Tensor,
    ) -> torch.Tensor:
        out, members = forward(x, list(stacks), relu_last, norm_eps)
        ctx.relu_last = relu_last  # type: ignore[attr-defined]
        ctx.norm_eps = norm_eps  # type: ignore[attr-defined]
        ctx.members = members  # type: ignore[attr-defined]
        ctx.save_for_backward(*stacks)
        return out

    @staticmethod
    def backward(  # type: ignore[override]
        ctx: torch.autograd.function.FunctionCtx, grad: torch.Tensor
    ) -> tuple[torch.Tensor | None, ...]:
        stacks = list(ctx.saved_tensors)  # type: ignore[attr-defined]
        needs = ctx.needs_input_grad  # type: ignore[attr-defined]
        grad_x, grads = backward(
            grad.contiguous(),
            ctx.members,  # type: ignore[attr-defined]
            stacks,
            relu_last=ctx.relu_last,  # type: ignore[attr-defined]
            need_x=needs[0],
            need_stacks=any(needs[3:]),
            norm_eps=ctx.norm_eps,  # type: ignore[attr-defined]
        )
        ctx.members = None  # type: ignore[attr-defined]
        return (grad_x, None, None, *(grads if grads is not None else [None] * len(stacks)))


def ensemble_mlp(
    x: torch.Tensor,
    stacks: list[torch.Tensor],
    relu_last: bool = False,
    norm_eps: list[float | None] | None = None,
) -> torch.Tensor:
    """``forward``'s output, differentiable as one autograd node (none at all when nothing
    needs a gradient, as in a target computation). Needs ``matmul.onednn_available()``."""
    if torch.is_grad_enabled() and (x.requires_grad or any(s.requires_grad for s in stacks)):
        return _Ensemble.apply(x, relu_last, norm_eps, *stacks)
    return forward(x, stacks, relu_last, norm_eps)[0]
