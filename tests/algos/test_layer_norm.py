"""LayerNorm critics (``hyperparameters.critic_layer_norm``): the stacked fast step computes
the same critic as the modules and trains like sb3-contrib's own loop over them (the
tolerances of ``test_tqc_equivalence``)."""

from __future__ import annotations

import numpy as np
import pytest
import sb3_contrib
import torch
from torch import nn

from sdrl_bench.algos.critic_ensemble import StackedCritic
from sdrl_bench.algos.layer_norm import LayerNormTQCPolicy
from sdrl_bench.algos.tqc import TQC
from tests.algos.test_tqc_equivalence import (
    LOSS_RTOL,
    NO_ONEDNN,
    OBS_DIM,
    PARAM_ATOL,
    PARAM_ATOL_ONEDNN,
    SpacesOnly,
    _fill,
    _state,
    _train_step,
)
from tests.algos.test_tqc_equivalence import _model as _equivalence_model

SIZE = {"net_arch": [64, 64], "n_critics": 3, "n_quantiles": 25}


def _model(cls, **extra):
    return _equivalence_model(cls, SIZE, LayerNormTQCPolicy, **extra)


def _perturb(module: nn.Module, seed: int = 0) -> None:
    """Move every parameter off its initial value (LayerNorm starts at weight 1, bias 0)."""
    gen = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for p in module.parameters():
            p.add_(0.1 * torch.randn(p.shape, generator=gen))


def test_critics_have_a_layer_norm_after_each_hidden_layer_and_take_the_fast_path():
    model = _model(TQC)
    assert model.fast_path_reason is None
    for critic in (model.critic, model.critic_target):
        kinds = [type(m).__name__ for m in critic.qf0]
        assert kinds == ["Linear", "LayerNorm", "ReLU"] * 2 + ["Linear"]
    assert not any(isinstance(m, nn.LayerNorm) for m in model.actor.modules())


PRODUCTS = ["blas", pytest.param("onednn", marks=NO_ONEDNN)]


@pytest.mark.parametrize("products", PRODUCTS)
def test_stacked_forward_is_the_modules_forward(products):
    model = _model(TQC)
    _perturb(model.critic)
    stacked = StackedCritic(model.critic, products)
    assert stacked.is_bound()
    gen = torch.Generator().manual_seed(1)
    obs = torch.randn(40, OBS_DIM, generator=gen)
    actions = torch.rand(40, 4, generator=gen) * 2 - 1
    with torch.no_grad():
        torch.testing.assert_close(
            stacked.forward(obs, actions), model.critic(obs, actions), atol=1e-5, rtol=0
        )


@pytest.mark.parametrize(
    ("compiled", "products"),
    [(True, "blas"), (False, "blas"), pytest.param(False, "onednn", marks=NO_ONEDNN)],
    ids=["compiled", "eager", "onednn"],
)
def test_twenty_steps_match_sb3_contrib_on_the_same_critics(compiled, products):
    stock = _model(sb3_contrib.TQC)
    _perturb(stock.policy)
    ours = _model(TQC, compile_loss=compiled, matmul=products)
    ours.set_parameters(stock.get_parameters())
    _fill([stock, ours])
    for k in range(20):
        theirs, mine = _train_step(stock, k), _train_step(ours, k)
        for key, value in theirs.items():
            assert mine[key] == pytest.approx(value, rel=LOSS_RTOL, abs=1e-7), (k, key)
    theirs, mine = _state(stock), _state(ours)
    assert any("qf0.1.weight" in key for key in mine)  # the LayerNorm weights are compared
    atol = PARAM_ATOL if products == "blas" else PARAM_ATOL_ONEDNN
    for key in theirs:
        torch.testing.assert_close(mine[key], theirs[key], atol=atol, rtol=0, msg=key)


def test_a_saved_model_loads_and_acts_the_same(tmp_path):
    model = _model(TQC)
    _perturb(model.policy)
    model.save(tmp_path / "ln.zip")
    loaded = TQC.load(tmp_path / "ln.zip")
    assert isinstance(loaded.policy, LayerNormTQCPolicy)
    obs = np.random.default_rng(1).normal(size=(16, OBS_DIM)).astype(np.float32)
    np.testing.assert_array_equal(
        loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0]
    )
    with torch.no_grad():
        o, a = torch.as_tensor(obs), torch.zeros(16, 4)
        torch.testing.assert_close(loaded.critic(o, a), model.critic(o, a))


def test_a_baseline_turns_it_on_and_a_bad_value_names_the_field():
    from sdrl_bench.algos.registry import build_learner
    from sdrl_bench.config.baseline import load_baseline
    from sdrl_bench.config.loading import SpecError

    tqc = load_baseline("tqc")
    for name in ("tqc", "tqc_sd", "tqc_lag", "tqc_pid"):  # the default protocol's tqc family
        assert load_baseline(name).hyperparameters["critic_layer_norm"] is True
    params = {**tqc.hyperparameters, "buffer_size": 500, "policy_kwargs": {"net_arch": [16]}}
    on = tqc.model_copy(update={"hyperparameters": {**params, "critic_layer_norm": True}})
    model = build_learner(on, SpacesOnly(), 0, None)
    assert isinstance(model.policy, LayerNormTQCPolicy) and model.fast_path_reason is None
    off = {**params, "critic_layer_norm": False}
    plain = build_learner(tqc.model_copy(update={"hyperparameters": off}), SpacesOnly(), 0, None)
    assert not any(isinstance(m, nn.LayerNorm) for m in plain.critic.modules())
    bad = tqc.model_copy(update={"hyperparameters": {**params, "critic_layer_norm": "yes"}})
    with pytest.raises(SpecError, match="critic_layer_norm"):
        build_learner(bad, SpacesOnly(), 0, None)


def test_a_layer_norm_the_stacked_step_cannot_compute_falls_back():
    model = _model(TQC)
    model.critic.qf1[1] = nn.LayerNorm(64, elementwise_affine=False)
    from sdrl_bench.algos import critic_ensemble

    reason = critic_ensemble.unsupported_reason(model.critic)
    assert reason is not None and "LayerNorm" in reason


def test_critics_whose_layer_norms_differ_in_eps_are_not_stacked():
    from sdrl_bench.algos import critic_ensemble

    model = _model(TQC)
    assert critic_ensemble.unsupported_reason(model.critic) is None
    model.critic.qf1[1].eps = 1e-3  # the stacked step would apply critic 0's eps to both
    reason = critic_ensemble.unsupported_reason(model.critic)
    assert reason is not None and "different eps" in reason
