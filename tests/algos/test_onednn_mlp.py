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


def _layer_by_layer(x, stacks, relu_last, linear=matmul.linear):  # type: ignore[no-untyped-def]
    n_layers = len(stacks) // 2
    outputs = []
    for c in range(stacks[0].shape[0]):
        h = x
        for i in range(n_layers):
            h = linear(h, stacks[2 * i][c], stacks[2 * i + 1][c])
            if i < n_layers - 1 or relu_last:
                h = h.relu()
        outputs.append(h)
    return torch.stack(outputs, dim=1)


@pytest.mark.parametrize(("dims", "members", "relu_last"), [([27, 64, 48, 25], 2, False),
                                                            ([23, 64, 64], 1, True)])  # fmt: skip
def test_forward_and_gradients_are_the_layer_by_layer_paths_bit_for_bit(dims, members, relu_last):
    x = torch.randn(96, dims[0], generator=torch.Generator().manual_seed(1))
    leaves = [s.requires_grad_() for s in _stacks(dims, members)]
    x_leaf = x.clone().requires_grad_()
    out = onednn_mlp.ensemble_mlp(x_leaf, leaves, relu_last=relu_last)
    grad = torch.randn(out.shape, generator=torch.Generator().manual_seed(2))
    mine = torch.autograd.grad(out, [x_leaf, *leaves], grad)

    ref_leaves = [s.detach().clone().requires_grad_() for s in leaves]
    ref_x = x.clone().requires_grad_()
    ref = _layer_by_layer(ref_x, ref_leaves, relu_last)
    theirs = torch.autograd.grad(ref, [ref_x, *ref_leaves], grad)
    assert torch.equal(out, ref)
    for a, b in zip(mine, theirs, strict=True):
        assert torch.equal(a, b)


def test_gradients_agree_with_float64_autograd():
    dims = [27, 64, 48, 25]
    stacks = _stacks(dims, 3)
    x = torch.randn(80, 27, generator=torch.Generator().manual_seed(3))
    out, members = onednn_mlp.forward(x, stacks)
    grad = torch.randn(out.shape, generator=torch.Generator().manual_seed(4))
    grad_x, grads = onednn_mlp.backward(grad, members, stacks, need_x=True)

    ref_stacks = [s.double().requires_grad_() for s in stacks]
    ref_x = x.double().requires_grad_()
    ref = _layer_by_layer(ref_x, ref_stacks, False, linear=torch.nn.functional.linear)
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
