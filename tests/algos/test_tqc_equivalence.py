"""Our TQC's fast gradient step is sb3-contrib's TQC step: same losses, same parameters.

From identical weights, optimizer state and replay data, each of 20 gradient steps draws the
same batch and the same Gaussian noise in both (the RNGs are re-seeded before each step), and
the logged losses and every parameter (actor, critics, target critics, entropy coefficient)
agree within float32 tolerance: relative 1e-5 for the losses and absolute 1e-5 for the
parameters (measured: losses within 2e-7 relative, parameters within 7e-7 after 20
steps, at both sizes). The batched ensemble sums in another
order than sb3-contrib's per-critic loop, so bit-identity is not expected. With the products
through oneDNN (``matmul="onednn"``) the losses agree as closely (2e-7), the parameters within
absolute 5e-5 (measured: 3.9e-6 at the default size, 1.2e-5 at the authors'): oneDNN rounds
its products differently from the MKL kernels stock sb3-contrib runs, and Adam's
normalisation (m / sqrt(v)) magnifies that in parameters whose gradients are near zero.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import sb3_contrib
import torch
from stable_baselines3.common.logger import configure

from sdrl_bench.algos.matmul import onednn_available
from sdrl_bench.algos.tqc import TQC
from sdrl_bench.config.cost_names import COST_NAMES

OBS_DIM, ACT_DIM = 23, 4  # the grasp task's spaces
SIZES = {
    "default": {"net_arch": [256, 256], "n_critics": 2, "n_quantiles": 25},
    "paper": {"net_arch": [512, 512, 512], "n_critics": 5, "n_quantiles": 25},
}
STEPS = 20
N_COSTS = len(COST_NAMES)
PARAM_ATOL = 1e-5
PARAM_ATOL_ONEDNN = 5e-5
LOSS_RTOL = 1e-5


class SpacesOnly(gym.Env):
    """The grasp task's observation and action spaces; the learner never steps it here."""

    observation_space = gym.spaces.Box(-np.inf, np.inf, (OBS_DIM,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (ACT_DIM,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return np.zeros(OBS_DIM, np.float32), {}

    def step(self, action):
        return np.zeros(OBS_DIM, np.float32), 0.0, False, False, {"cost": np.zeros(N_COSTS)}


def _model(cls, policy_kwargs, policy="MlpPolicy", **extra):
    model = cls(
        policy,
        SpacesOnly(),
        seed=0,
        verbose=0,
        learning_starts=0,
        batch_size=64,
        buffer_size=1000,
        top_quantiles_to_drop_per_net=2,
        policy_kwargs=policy_kwargs,
        **extra,
    )
    model.set_logger(configure(None, []))
    return model


def _fill(models, n=600, seed=0):
    rng = np.random.default_rng(seed)
    obs = rng.normal(size=(n + 1, OBS_DIM)).astype(np.float32)
    actions = rng.uniform(-1, 1, size=(n, ACT_DIM)).astype(np.float32)
    rewards = rng.normal(size=n).astype(np.float32)
    dones = rng.random(n) < 0.05
    for i in range(n):
        for model in models:
            model.replay_buffer.add(
                obs[i : i + 1], obs[i + 1 : i + 2], actions[i : i + 1],
                rewards[i : i + 1], dones[i : i + 1], [{}],
            )  # fmt: skip


def _train_step(model, k):
    torch.manual_seed(k)
    np.random.seed(k)  # SB3's replay sampling draws from numpy's global RNG
    model.train(gradient_steps=1, batch_size=64)
    return {k: v for k, v in model.logger.name_to_value.items() if k.endswith(("loss", "coef"))}


def _state(model):
    state = {f"policy.{k}": v for k, v in model.policy.state_dict().items()}
    state["log_ent_coef"] = model.log_ent_coef.detach()
    return state


NO_ONEDNN = pytest.mark.skipif(not onednn_available(), reason="this torch build has no oneDNN")


@pytest.fixture(
    scope="module",
    params=[
        ("default", True, "blas"),
        ("paper", True, "blas"),
        ("default", False, "blas"),
        pytest.param(("default", False, "onednn"), marks=NO_ONEDNN),
        pytest.param(("paper", True, "onednn"), marks=NO_ONEDNN),
    ],
    ids=["default", "paper", "default-eager", "default-onednn", "paper-onednn"],
)
def pair(request):
    size, compiled, products = request.param
    stock = _model(sb3_contrib.TQC, SIZES[size])
    ours = _model(TQC, SIZES[size], compile_loss=compiled, matmul=products)
    assert ours.matmul_backend == products
    ours.set_parameters(stock.get_parameters())
    _fill([stock, ours])
    return stock, ours


def test_same_losses_and_parameters_as_sb3_contrib(pair):
    stock, ours = pair
    assert ours.fast_path_reason is None
    for k in range(STEPS):
        theirs, mine = _train_step(stock, k), _train_step(ours, k)
        assert theirs.keys() == mine.keys() and {"train/critic_loss", "train/actor_loss"} <= set(
            mine
        )
        for key, value in theirs.items():
            assert mine[key] == pytest.approx(value, rel=LOSS_RTOL, abs=1e-7), (k, key)
    theirs, mine = _state(stock), _state(ours)
    assert theirs.keys() == mine.keys()
    atol = PARAM_ATOL if ours.matmul_backend == "blas" else PARAM_ATOL_ONEDNN
    for key in theirs:
        torch.testing.assert_close(mine[key], theirs[key], atol=atol, rtol=0, msg=key)
    for name in ("actor", "critic"):
        a = getattr(stock, name).optimizer.state_dict()["state"]
        b = getattr(ours, name).optimizer.state_dict()["state"]
        assert a.keys() == b.keys()
        for index in a:
            assert float(b[index]["step"]) == float(a[index]["step"]) == STEPS
            torch.testing.assert_close(b[index]["exp_avg"], a[index]["exp_avg"], atol=1e-6, rtol=0)


def test_saved_model_loads_in_sb3_contrib_and_acts_the_same(pair, tmp_path):
    _, ours = pair
    ours.save(tmp_path / "ours.zip")
    stock = sb3_contrib.TQC.load(tmp_path / "ours.zip")
    obs = np.random.default_rng(1).normal(size=(32, OBS_DIM)).astype(np.float32)
    mine, _ = ours.predict(obs, deterministic=True)
    theirs, _ = stock.predict(obs, deterministic=True)
    np.testing.assert_array_equal(mine, theirs)
    for name in ("actor", "critic"):
        saved = getattr(stock, name).optimizer.state_dict()
        live = getattr(ours, name).optimizer.state_dict()
        for index, entry in live["state"].items():
            torch.testing.assert_close(saved["state"][index]["exp_avg_sq"], entry["exp_avg_sq"])


def test_training_continues_after_a_load_from_stock(tmp_path):
    """A stock checkpoint (state in sb3-contrib's own tensors) loads into ours, which rebinds
    its flat buffers to the loaded state and then steps exactly like stock from there."""
    stock = _model(sb3_contrib.TQC, SIZES["default"])
    _fill([stock])
    for k in range(3):
        _train_step(stock, k)
    stock.save(tmp_path / "stock.zip")
    stock.save_replay_buffer(tmp_path / "buffer.pkl")
    ours = TQC.load(tmp_path / "stock.zip")
    ours.load_replay_buffer(tmp_path / "buffer.pkl")
    ours.set_logger(configure(None, []))
    for k in range(3, 6):
        theirs, mine = _train_step(stock, k), _train_step(ours, k)
        assert mine["train/critic_loss"] == pytest.approx(theirs["train/critic_loss"], rel=1e-5)
    for key, value in _state(stock).items():
        torch.testing.assert_close(_state(ours)[key], value, atol=PARAM_ATOL, rtol=0, msg=key)


def test_unsupported_configuration_falls_back_with_a_reason(caplog):
    with caplog.at_level("WARNING", logger="sdrl_bench.algos.tqc"):
        model = _model(TQC, {"net_arch": [16], "n_critics": 2, "n_quantiles": 5}, use_sde=True)
    assert model.fast_path_reason == "use_sde=True"
    assert "use_sde=True" in caplog.text
    _fill([model], n=80)
    _train_step(model, 0)  # sb3-contrib's own train, with the fused loss
    assert np.isfinite(model.logger.name_to_value["train/critic_loss"])


def test_other_activation_falls_back():
    model = _model(
        TQC, {"net_arch": [16], "n_critics": 2, "n_quantiles": 5, "activation_fn": torch.nn.Tanh}
    )
    assert model.fast_path_reason is not None and "Tanh" in model.fast_path_reason


def test_flat_adam_is_torch_fused_adam_bit_for_bit():
    """FlatAdam steps every parameter exactly as torch.optim.Adam(fused=True) does, and as the
    default Adam SB3 builds to float32 rounding (zero gradients included); the optimizer's own
    state (what a checkpoint saves) is always the live moments."""
    from sdrl_bench.algos.flat_params import FlatAdam, FlatParams

    def net():
        torch.manual_seed(0)
        return torch.nn.Sequential(torch.nn.Linear(7, 5), torch.nn.ReLU(), torch.nn.Linear(5, 3))

    fused_ref, default_ref, flat_net = net(), net(), net()
    kwargs = {"lr": 1e-2, "weight_decay": 1e-3}
    fused = torch.optim.Adam(fused_ref.parameters(), fused=True, **kwargs)
    default = torch.optim.Adam(default_ref.parameters(), **kwargs)
    opt = torch.optim.Adam(flat_net.parameters(), **kwargs)
    flat = FlatParams([(m, n) for m in flat_net for n, _ in m.named_parameters(recurse=False)])
    adam = FlatAdam(opt, flat, list(flat_net.parameters()))
    gen = torch.Generator().manual_seed(1)
    for step in range(30):
        grads = [torch.randn(p.shape, generator=gen) * 10.0 ** -(step % 8) for p in flat.params]
        grads[1].zero_()  # a bias whose gradient is always zero: exp_avg_sq stays exactly 0
        for ref in (fused_ref, default_ref):
            for p, g in zip(ref.parameters(), grads, strict=True):
                p.grad = g.clone()
        fused.step()
        default.step()
        adam.step(grads)
    for a, b, c in zip(
        fused_ref.parameters(), flat_net.parameters(), default_ref.parameters(), strict=True
    ):
        assert torch.equal(a, b)
        torch.testing.assert_close(b, c, atol=1e-6, rtol=0)
    saved, live = fused.state_dict()["state"], opt.state_dict()["state"]
    for index in saved:
        assert torch.equal(saved[index]["exp_avg_sq"], live[index]["exp_avg_sq"])
        assert float(saved[index]["step"]) == float(live[index]["step"]) == 30


def test_lagrangian_variant_trains_through_the_fast_path_like_stock():
    """tqc_lag's learner (CostReplayBuffer re-pricing rewards with the multipliers at sampling
    time) takes the fast step and matches stock sb3-contrib on the same penalised batches."""
    from types import SimpleNamespace

    from sdrl_bench.algos.buffers import CostReplayBuffer

    extra = {"replay_buffer_class": CostReplayBuffer, "replay_buffer_kwargs": {"n_costs": 6}}
    stock = _model(sb3_contrib.TQC, SIZES["default"], **extra)
    ours = _model(TQC, SIZES["default"], **extra)
    ours.set_parameters(stock.get_parameters())
    assert ours.fast_path_reason is None
    rng = np.random.default_rng(2)
    obs = rng.normal(size=(301, OBS_DIM)).astype(np.float32)
    for i in range(300):
        info = {"cost": (rng.random(6) < 0.3).astype(float)}
        action = rng.uniform(-1, 1, (1, ACT_DIM)).astype(np.float32)
        for model in (stock, ours):
            model.replay_buffer.add(
                obs[i : i + 1], obs[i + 1 : i + 2], action,
                np.array([0.0]), np.array([False]), [info],
            )  # fmt: skip
    lam = SimpleNamespace(values=np.array([2.0, 0.0, 1.0, 0.5, 0.0, 3.0]))
    for model in (stock, ours):
        model.replay_buffer.multipliers = lam
    for k in range(5):
        theirs, mine = _train_step(stock, k), _train_step(ours, k)
        assert mine["train/critic_loss"] == pytest.approx(theirs["train/critic_loss"], rel=1e-5)
    torch.manual_seed(0)
    np.random.seed(0)
    penalised = ours.replay_buffer.sample(64).rewards
    assert float(penalised.min()) < 0  # every raw reward is 0: the penalty is applied
