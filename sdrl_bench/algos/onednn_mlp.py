"""An ensemble of ReLU MLPs through oneDNN, forward and backward written out, one autograd node.

TQC's gradient step runs its critics three times (target, critic update, actor update) and its
actor twice, all small ReLU MLPs at batch 256. With a layer per autograd node, the step's
eager bookkeeping (a node, a saved-tensor set and a gradient slot per layer, ReLU and slice)
cost about as much as its small products. Here an ensemble of ``C`` MLPs on one input,
member ``c``'s layer ``l`` being ``stacks[2 l][c]`` (weight, (out, in)) and
``stacks[2 l + 1][c]`` (bias, (out,)), runs as:

- forward: per member and layer one oneDNN product with the bias and the ReLU fused
  (``_linear_pointwise``'s post-op), the activations kept for the backward;
- backward (``backward``): per member and layer the ReLU mask, the weight gradient
  ``g^T h`` and bias gradient ``sum g`` if the stacks want them (the critic update), the input
  gradient ``g W`` if the layer below or the input wants it (the actor update asks for the
  input's only).

The critic update calls ``forward`` and ``backward`` directly with the loss gradient, no
autograd at all; the actor update goes through ``ensemble_mlp``, one autograd node. The
arithmetic is that of ``matmul.linear`` layer by layer (the same products in the same order),
so the two agree bit for bit.
"""

from __future__ import annotations

import torch

from sdrl_bench.algos import matmul

Activations = list[list[torch.Tensor]]
"""Per member, ``[x, h_1, ..., h_L]``: the input and each layer's output."""


def forward(
    x: torch.Tensor, stacks: list[torch.Tensor], relu_last: bool = False
) -> tuple[torch.Tensor, Activations]:
    """``(B, C, out)`` and the activations: ReLU after every layer but the last (after the last
    too with ``relu_last``)."""
    n_layers = len(stacks) // 2
    weights = [stacks[2 * i].unbind(0) for i in range(n_layers)]
    biases = [stacks[2 * i + 1].unbind(0) for i in range(n_layers)]
    members: Activations = []
    for c in range(len(weights[0])):
        h, outputs = x, [x]
        for i in range(n_layers):
            relu = i < n_layers - 1 or relu_last
            h = matmul.product(h, weights[i][c], biases[i][c], relu=relu)
            outputs.append(h)
        members.append(outputs)
    last = [outputs[-1] for outputs in members]
    return (last[0].unsqueeze(1) if len(last) == 1 else torch.stack(last, dim=1)), members


def backward(
    grad: torch.Tensor,
    members: Activations,
    stacks: list[torch.Tensor],
    relu_last: bool = False,
    need_x: bool = False,
    need_stacks: bool = True,
) -> tuple[torch.Tensor | None, list[torch.Tensor] | None]:
    """The gradients with respect to ``x`` (if ``need_x``) and to the stacks (if
    ``need_stacks``, in ``stacks``' order and shapes) of a loss whose gradient with respect to
    ``forward``'s output is ``grad`` ``(B, C, out)``."""
    n_layers = len(stacks) // 2
    weights = [stacks[2 * i].unbind(0) for i in range(n_layers)]
    grad_w: list[list[torch.Tensor]] = [[] for _ in range(n_layers)]
    grad_b: list[list[torch.Tensor]] = [[] for _ in range(n_layers)]
    grad_x = None
    for c, outputs in enumerate(members):
        g = grad[:, c]
        for i in reversed(range(n_layers)):
            if i < n_layers - 1 or relu_last:  # the ReLU's mask, from its output
                g = torch.ops.aten.threshold_backward(g, outputs[i + 1], 0)
            if need_stacks:
                grad_w[i].append(matmul.product(g.t(), outputs[i].t()))
                grad_b[i].append(g.sum(0))
            if i == 0 and not need_x:
                break
            g = matmul.product(g, weights[i][c].t())
        if need_x:
            grad_x = g if grad_x is None else grad_x + g
    if not need_stacks:
        return grad_x, None
    grads = []
    for i in range(n_layers):
        grads += [torch.stack(grad_w[i]), torch.stack(grad_b[i])]
    return grad_x, grads


class _Ensemble(torch.autograd.Function):
    @staticmethod
    def forward(  # type: ignore[override]
        ctx: torch.autograd.function.FunctionCtx,
        x: torch.Tensor,
        relu_last: bool,
        *stacks: torch.Tensor,
    ) -> torch.Tensor:
        out, members = forward(x, list(stacks), relu_last)
        ctx.relu_last = relu_last  # type: ignore[attr-defined]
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
            need_stacks=any(needs[2:]),
        )
        ctx.members = None  # type: ignore[attr-defined]
        return (grad_x, None, *(grads if grads is not None else [None] * len(stacks)))


def ensemble_mlp(
    x: torch.Tensor, stacks: list[torch.Tensor], relu_last: bool = False
) -> torch.Tensor:
    """``forward``'s output, differentiable as one autograd node (none at all when nothing
    needs a gradient, as in a target computation). Needs ``matmul.onednn_available()``."""
    if torch.is_grad_enabled() and (x.requires_grad or any(s.requires_grad for s in stacks)):
        return _Ensemble.apply(x, relu_last, *stacks)
    return forward(x, stacks, relu_last)[0]
