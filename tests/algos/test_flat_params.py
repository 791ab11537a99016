"""``adam_step`` (torch's fused Adam on an optimizer's own state) is ``optimizer.step()``, also
for strided gradients: the LayerNorm critics' batch-major products hand over the gradient of a
weight read transposed, which the fused kernel would otherwise apply element by element in
memory order, to the wrong entries."""

from __future__ import annotations

import torch

from sdrl_bench.algos.flat_params import adam_step


def test_adam_step_with_a_transposed_gradient_is_optimizer_step():
    gen = torch.Generator().manual_seed(0)
    start = torch.randn(3, 5, generator=gen)
    reference, ours = start.clone().requires_grad_(), start.clone().requires_grad_()
    stock = torch.optim.Adam([reference], lr=0.1)
    fast = torch.optim.Adam([ours], lr=0.1)
    for _ in range(3):
        grad = torch.randn(5, 3, generator=gen).t()  # (3, 5), not contiguous
        assert not grad.is_contiguous()
        reference.grad = grad.contiguous()
        stock.step()
        adam_step(fast, [grad])
    torch.testing.assert_close(ours, reference, atol=1e-6, rtol=0)
