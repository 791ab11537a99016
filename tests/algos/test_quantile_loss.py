"""The fused quantile Huber loss equals sb3-contrib's, in value and gradient, and TQC uses it."""

from __future__ import annotations

import pytest
import torch
from sb3_contrib.common.utils import quantile_huber_loss as sb3_loss
from sb3_contrib.tqc import tqc as sb3_tqc_module

from sdrl_bench.algos.quantile_loss import quantile_huber_loss
from sdrl_bench.algos.tqc import fused_quantile_loss

SHAPES = [
    ((64, 5, 25), (64, 1, 115)),  # TQC: one pooled target for every critic
    ((16, 3, 7), (16, 3, 9)),  # per-critic targets
    ((32, 11), (32, 13)),  # QR-DQN
]


def _loss_and_grads(fn, current, target, **kwargs):
    current = current.clone().requires_grad_()
    target = target.clone().requires_grad_()
    loss = fn(current, target, **kwargs)
    loss.backward()
    return loss.detach(), current.grad, target.grad


@pytest.mark.parametrize("sum_over_quantiles", [False, True])
@pytest.mark.parametrize(("current_shape", "target_shape"), SHAPES)
def test_matches_sb3_contrib(current_shape, target_shape, sum_over_quantiles):
    gen = torch.Generator().manual_seed(0)
    # Scale 2 puts pairs on both sides of the Huber kink at |d| = 1 and of d = 0.
    current = 2 * torch.randn(current_shape, generator=gen)
    target = 2 * torch.randn(target_shape, generator=gen)
    reduction = {"sum_over_quantiles": sum_over_quantiles}
    ours = _loss_and_grads(quantile_huber_loss, current, target, **reduction)
    theirs = _loss_and_grads(sb3_loss, current, target, **reduction)
    for a, b in zip(ours, theirs, strict=True):
        torch.testing.assert_close(a, b, rtol=1e-5, atol=1e-9)


def test_given_cum_prob_is_used():
    gen = torch.Generator().manual_seed(1)
    current, target = torch.randn(8, 2, 5, generator=gen), torch.randn(8, 1, 6, generator=gen)
    cum_prob = torch.rand(1, 1, 5, 1, generator=gen)
    ours = _loss_and_grads(quantile_huber_loss, current, target, cum_prob=cum_prob)
    theirs = _loss_and_grads(sb3_loss, current, target, cum_prob=cum_prob)
    for a, b in zip(ours, theirs, strict=True):
        torch.testing.assert_close(a, b, rtol=1e-5, atol=1e-9)


def test_gradient_is_the_derivative_of_the_value():
    gen = torch.Generator().manual_seed(2)
    current = torch.randn(4, 2, 3, generator=gen, dtype=torch.float64, requires_grad=True)
    target = torch.randn(4, 1, 5, generator=gen, dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(
        lambda c, t: quantile_huber_loss(c, t, sum_over_quantiles=False), (current, target)
    )


def test_bad_shapes_are_rejected():
    with pytest.raises(ValueError, match="dims"):
        quantile_huber_loss(torch.zeros(4, 2, 3), torch.zeros(4, 5))
    with pytest.raises(ValueError, match="batch size"):
        quantile_huber_loss(torch.zeros(4, 3), torch.zeros(5, 3))


def test_swap_is_undone_even_on_error():
    original = sb3_tqc_module.quantile_huber_loss
    with pytest.raises(RuntimeError), fused_quantile_loss():
        assert sb3_tqc_module.quantile_huber_loss is quantile_huber_loss
        raise RuntimeError
    assert sb3_tqc_module.quantile_huber_loss is original


@pytest.mark.parametrize(
    ("extra", "patched"),
    [
        # sb3-contrib's own train (the fallback path) must look the loss up in its module.
        ({"use_sde": True}, "sdrl_bench.algos.tqc.quantile_huber_loss"),
        # The eager fast path with MKL's products: autograd through the fused loss.
        (
            {"compile_loss": False, "matmul": "blas"},
            "sdrl_bench.algos.critic_loss.fused_quantile_huber_loss",
        ),
        # With oneDNN's: the loss and its gradient written out in one pass.
        (
            {"compile_loss": False, "matmul": "onednn"},
            "sdrl_bench.algos.quantile_loss.loss_and_grad",
        ),
    ],
)
def test_tqc_trains_with_the_fused_loss(monkeypatch, extra, patched):
    """Guards the seams: if sb3-contrib stops looking the loss up in its module, or an eager
    fast path stops using its loss, this fails. Each matrix-product library is named, so the
    test does not depend on the one ``auto`` picks on the host."""
    import importlib

    import gymnasium as gym
    import numpy as np

    from sdrl_bench.algos.tqc import TQC

    module, name = patched.rsplit(".", 1)
    original = getattr(importlib.import_module(module), name)
    calls = []

    def counting(*args, **kwargs):
        calls.append(1)
        return original(*args, **kwargs)

    monkeypatch.setattr(patched, counting)
    env = gym.make("Pendulum-v1")
    model = TQC(
        "MlpPolicy",
        env,
        learning_starts=10,
        batch_size=8,
        seed=0,
        verbose=0,
        policy_kwargs={"net_arch": [8], "n_critics": 2, "n_quantiles": 5},
        **extra,
    )
    model.learn(20)
    assert len(calls) == 10
    assert np.isfinite(model.logger.name_to_value["train/critic_loss"])
