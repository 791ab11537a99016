"""The oneDNN ensemble MLP (``sdrl_bench.algos.onednn_mlp``): the same bits as the layer-by-layer
path it replaces, gradients equal to autograd's, and no gradient computed that was not asked for."""

from __future__ import annotations

import itertools

import pytest
import torch

from sdrl_bench.algos import matmul, onednn_mlp
from tests.algos.test_tqc_equivalence import NO_ONEDNN

pytestmark = NO_ONEDNN


def _stacks(dims: list[int], members: int, seed: int = 0) -> list[torch.Tensor]:
    gen = torch.Generator().manual_seed(seed)
    stacks = []
    for n_in, n_out in itertools.pairwise(dims):
        stacks.append(torch.randn(members, n_out, n_in, generator=gen) * n_in**-0.5)
        stacks.append(torch.randn(members, n_out, generator=gen) * 0.1)
    return stacks


def _with_norms(stacks: list[torch.Tensor], seed: int = 7) -> list[torch.Tensor]:
    """``stacks`` with a LayerNorm's weight and bias after each hidden layer's."""
    gen = torch.Generator().manual_seed(seed)
    out, n_layers = [], len(stacks) // 2
    for i in range(n_layers):
        out += stacks[2 * i : 2 * i + 2]
        if i < n_layers - 1:
            shape = stacks[2 * i + 1].shape
            out += [
                1 + 0.1 * torch.randn(shape, generator=gen),
                0.1 * torch.randn(shape, generator=gen),
            ]
    return out


def _layer_by_layer(x, stacks, relu_last, linear=matmul.linear, eps=None):  # type: ignore[no-untyped-def]
    """The reference: each member's layers one by one, autograd's ops (``F.layer_norm``)."""
    eps = eps or [None] * (len(stacks) // 2)
    outputs = []
    for c in range(stacks[0].shape[0]):
        h, at = x, 0
        for i, e in enumerate(eps):
            h = linear(h, stacks[at][c], stacks[at + 1][c])
            at += 2
            if e is not None:
                h = torch.nn.functional.layer_norm(
                    h, (h.shape[-1],), stacks[at][c], stacks[at + 1][c], eps=e
                )
                at += 2
            if i < len(eps) - 1 or relu_last:
                h = h.relu()
        outputs.append(h)
    return torch.stack(outputs, dim=1)


@pytest.mark.parametrize(
    ("dims", "members", "relu_last", "norms"),
    [([27, 64, 48, 25], 2, False, False), ([23, 64, 64], 1, True, False),
     ([27, 64, 48, 25], 3, False, True)],
    ids=["critics", "actor", "layer-norm-critics"],
)  # fmt: skip
def test_forward_and_gradients_are_the_layer_by_layer_paths_bit_for_bit(
    dims, members, relu_last, norms
):
    x = torch.randn(96, dims[0], generator=torch.Generator().manual_seed(1))
    stacks = _stacks(dims, members)
    eps = [1e-5] * (len(dims) - 2) + [None] if norms else None
    leaves = [s.requires_grad_() for s in (_with_norms(stacks) if norms else stacks)]
    x_leaf = x.clone().requires_grad_()
    out = onednn_mlp.ensemble_mlp(x_leaf, leaves, relu_last=relu_last, norm_eps=eps)
    grad = torch.randn(out.shape, generator=torch.Generator().manual_seed(2))
    mine = torch.autograd.grad(out, [x_leaf, *leaves], grad)

    ref_leaves = [s.detach().clone().requires_grad_() for s in leaves]
    ref_x = x.clone().requires_grad_()
    ref = _layer_by_layer(ref_x, ref_leaves, relu_last, eps=eps)
    theirs = torch.autograd.grad(ref, [ref_x, *ref_leaves], grad)
    assert torch.equal(out, ref)
    for a, b in zip(mine, theirs, strict=True):
        assert torch.equal(a, b)


@pytest.mark.parametrize("norms", [False, True], ids=["plain", "layer-norm"])
def test_gradients_agree_with_float64_autograd(norms):
    dims = [27, 64, 48, 25]
    stacks = _stacks(dims, 3)
    eps = [1e-5, 1e-5, None] if norms else None
    stacks = _with_norms(stacks) if norms else stacks
    x = torch.randn(80, 27, generator=torch.Generator().manual_seed(3))
    out, members = onednn_mlp.forward(x, stacks, norm_eps=eps)
    grad = torch.randn(out.shape, generator=torch.Generator().manual_seed(4))
    grad_x, grads = onednn_mlp.backward(grad, members, stacks, need_x=True, norm_eps=eps)

    ref_stacks = [s.double().requires_grad_() for s in stacks]
    ref_x = x.double().requires_grad_()
    ref = _layer_by_layer(ref_x, ref_stacks, False, linear=torch.nn.functional.linear, eps=eps)
    theirs = torch.autograd.grad(ref, [ref_x, *ref_stacks], grad.double())
    torch.testing.assert_close(out.double(), ref, atol=1e-5, rtol=1e-5)
    assert grads is not None
    for a, b in zip([grad_x, *grads], theirs, strict=True):
        assert a is not None and a.shape == b.shape
        torch.testing.assert_close(a.double(), b, atol=1e-4, rtol=1e-4)


def test_only_the_gradients_asked_for_are_computed():
    stacks = _stacks([27, 32, 25], 2)
    x = torch.randn(16, 27)
    out, members = onednn_mlp.forward(x, stacks)
    grad = torch.ones_like(out)
    grad_x, grads = onednn_mlp.backward(grad, members, stacks, need_x=False, need_stacks=True)
    assert grad_x is None and grads is not None and len(grads) == len(stacks)
    grad_x, grads = onednn_mlp.backward(grad, members, stacks, need_x=True, need_stacks=False)
    assert grads is None and grad_x is not None and grad_x.shape == x.shape
    # Through autograd: detached stacks (the actor update) give the input's gradient only.
    x_leaf = x.clone().requires_grad_()
    out = onednn_mlp.ensemble_mlp(x_leaf, stacks)
    (only_x,) = torch.autograd.grad(out.sum(), [x_leaf])
    torch.testing.assert_close(only_x, grad_x)


def test_without_anything_to_differentiate_no_graph_is_built():
    stacks = [s.requires_grad_() for s in _stacks([27, 32, 25], 2)]
    with torch.no_grad():
        out = onednn_mlp.ensemble_mlp(torch.randn(8, 27), stacks)
    assert out.grad_fn is None and out.shape == (8, 2, 25)
    detached = [s.detach() for s in stacks]
    assert onednn_mlp.ensemble_mlp(torch.randn(8, 27), detached).grad_fn is None
