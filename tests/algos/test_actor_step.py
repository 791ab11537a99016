"""The actor update written out (``sdrl_bench.algos.actor_step``): the same sample, loss and
gradients as autograd through sb3's formulas, bit for bit, at both learner sizes."""

from __future__ import annotations

import pytest
import torch

from sdrl_bench.algos.critic_loss import actor_objective
from sdrl_bench.algos.tqc import TQC
from tests.algos.test_tqc_equivalence import NO_ONEDNN, SIZES, _fill, _model

pytestmark = NO_ONEDNN


@pytest.mark.parametrize("size", ["default", "paper"])
def test_sample_loss_and_gradients_are_autograds_bit_for_bit(size):
    model = _model(TQC, SIZES[size], compile_loss=False, matmul="onednn")
    _fill([model])
    fast = model._bound()
    written = fast.written_actor
    assert written is not None
    data = model.replay_buffer.sample(256)
    ent_coef = torch.tensor([0.3])
    torch.manual_seed(5)
    sample = written.sample(data.observations)
    torch.manual_seed(5)
    actions, log_prob = model._actor_sample(data.observations)  # autograd's graph
    assert torch.equal(sample.action, actions) and torch.equal(sample.log_prob, log_prob)

    frozen = [t.detach() for t in fast.critic.tensors]
    loss, by_param = written.loss_and_grads(
        sample, fast.critic, frozen, data.observations, ent_coef
    )
    expected = actor_objective(
        fast.critic, frozen, data.observations, actions, log_prob.reshape(-1, 1), ent_coef
    )
    grads = torch.autograd.grad(expected, fast.actor.params)
    assert torch.equal(loss, expected.detach())
    assert set(by_param) == set(fast.actor.params)
    for param, grad in zip(fast.actor.params, grads, strict=True):
        assert by_param[param].shape == param.shape
        assert torch.equal(by_param[param], grad), tuple(param.shape)


def test_a_clamped_log_std_passes_no_gradient():
    """Where the raw log-std lies outside sb3's clamp, its gradient is zero (as autograd's)."""
    model = _model(TQC, SIZES["default"], compile_loss=False, matmul="onednn")
    _fill([model])
    fast = model._bound()
    with torch.no_grad():
        model.actor.log_std.bias[:2] = 10.0  # far above LOG_STD_MAX for two action dims
    data = model.replay_buffer.sample(64)
    sample = fast.written_actor.sample(data.observations)
    assert not sample.log_std_passed[:, :2].any() and sample.log_std_passed[:, 2:].all()
    frozen = [t.detach() for t in fast.critic.tensors]
    _, by_param = fast.written_actor.loss_and_grads(
        sample, fast.critic, frozen, data.observations, torch.tensor([0.3])
    )
    assert torch.all(by_param[model.actor.log_std.bias][:2] == 0)
    assert torch.all(by_param[model.actor.log_std.bias][2:] != 0)
