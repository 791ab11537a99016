"""The cost critic of the SAC-Lag-style Lagrangian: its TD step learns discounted costs, its
penalty moves only the actor, and a TQC with one trains, prices and saves it."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th

from sdrl_bench.algos import registry
from sdrl_bench.algos.cost_critic import CostCritics
from sdrl_bench.algos.tqc import TQC
from sdrl_bench.config.baseline import load_baseline
from sdrl_bench.config.cost_names import COST_NAMES
from sdrl_bench.config.loading import lists_to_tuples
from sdrl_bench.config.protocol import load_protocol
from sdrl_bench.envs.factory import baseline_env


def test_the_td_step_learns_the_discounted_cost_of_each_constrained_cost() -> None:
    th.manual_seed(0)
    critics = CostCritics(3, 2, [0, 5], (32, 32), learning_rate=3e-3, tau=0.05)
    obs, act = th.randn(256, 3), th.rand(256, 2) * 2 - 1
    costs = th.tensor([[1.0, 0.0]]).repeat(256, 1)  # the first cost fires every step
    zeros = th.zeros(256, 1)
    for _ in range(1500):
        critics.td_step(obs, act, costs, obs, act, zeros, 0.5)
        critics.polyak()
    q = critics.critic(obs, act).mean(dim=0)
    assert q[0].item() == pytest.approx(2.0, abs=0.1)  # 1 / (1 - 0.5)
    assert abs(q[1].item()) < 0.05


def test_the_penalty_differentiates_in_the_actions_only() -> None:
    critics = CostCritics(3, 2, [1], (16,), learning_rate=1e-3, tau=0.005)
    actions = th.zeros(8, 2, requires_grad=True)
    penalty = critics.penalty(th.randn(8, 3), actions, th.tensor([2.0]))
    (grad,) = th.autograd.grad(penalty, [actions])
    assert grad.abs().sum() > 0
    assert all(p.grad is None for p in critics.critic.parameters())
    zero = critics.penalty(th.randn(8, 3), actions, th.tensor([0.0]))
    assert zero.item() == 0.0


def _model(steps: int, price: float = 1.0) -> tuple[TQC, object, dict]:
    spec = load_baseline("tqc_lag_critic")
    hyper = {**spec.hyperparameters, "learning_starts": 100, "buffer_size": 2000}
    spec = spec.model_copy(update={"hyperparameters": lists_to_tuples(hyper)})
    env = baseline_env("grasp_human", spec)
    multipliers = registry.make_multiplier_state(spec, load_protocol("default"))
    model = registry.build_learner(spec, env, seed=0, multipliers=multipliers)
    multipliers.values[:] = np.where(multipliers.active, price, 0.0)
    initial = {k: v.clone() for k, v in model.cost_critics.critic.state_dict().items()}
    model.learn(total_timesteps=steps)
    return model, multipliers, initial


def test_tqc_with_a_cost_critic_trains_it_prices_it_and_saves_it(tmp_path) -> None:
    model, multipliers, initial = _model(160)
    active = [i for i, a in enumerate(multipliers.active) if a]
    assert model.cost_critic_costs == tuple(active)
    assert "cube_collision" not in [COST_NAMES[i] for i in active]  # tqc_lag's dual settings
    assert model.replay_buffer.multipliers is None  # rewards are not re-priced
    assert model.cost_multipliers is multipliers
    assert model.replay_buffer.last_cost_returns.shape == (256, len(active))
    trained = model.cost_critics.critic.state_dict()
    assert all(not th.equal(trained[k], initial[k]) for k in initial), "the critic trained"
    path = tmp_path / "model.zip"
    model.save(path)
    loaded = TQC.load(path)
    for name, tensor in model.cost_critics.state_dict().items():
        assert th.equal(tensor, loaded.cost_critics.state_dict()[name]), name
    assert loaded.cost_critic_costs == model.cost_critic_costs


def test_the_multipliers_price_the_cost_critic_in_the_actors_updates() -> None:
    priced, _, _ = _model(140, price=5.0)
    free, _, _ = _model(140, price=0.0)
    actor = [p for p, q in zip(priced.actor.parameters(), free.actor.parameters(), strict=True)]
    differs = [
        not th.equal(p, q)
        for p, q in zip(priced.actor.parameters(), free.actor.parameters(), strict=True)
    ]
    assert actor and any(differs)
