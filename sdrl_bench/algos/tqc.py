"""sb3-contrib's TQC with a faster gradient step: same algorithm, hyperparameters, saved format.

``TQC.train`` below is sb3-contrib's ``TQC.train`` step for step (Kuznetsov et al. 2020: the
entropy coefficient, the truncated quantile target, the quantile Huber critic loss, the
actor loss, the Polyak update), with the work arranged for a CPU:

- the critics run as one stacked ensemble (``critic_ensemble``): one batched matrix product per
  layer for all critics instead of a Python loop over them;
- the critic loss (ensemble forward and quantile Huber loss) is ``torch.compile``-d, forward
  and backward (``critic_loss``; eagerly, it uses the fused quantile loss of ``quantile_loss``);
  with oneDNN products (``matmul="onednn"``) the critic and actor updates are written out
  instead, with no autograd graph (``CriticLoss.value_and_grads``, ``actor_step``,
  ``onednn_mlp``);
- the actor update differentiates through the critics with their weights detached, so no
  critic weight gradient is computed only to be thrown away (SB3 computes and discards them);
- the actor's and the critics' parameters each live in one flat buffer (``flat_params``), so
  each Adam step (torch's own functional Adam) and the Polyak update are a few kernels over one
  tensor; the actor's squashed Gaussian is computed directly (sb3's formulas, without building
  and validating a ``torch.distributions`` object twice per step); the losses are read once
  per ``train`` call.

RNG use (replay sampling through ``replay_buffer.sample``, the actor's two Gaussian draws) is
the same as sb3-contrib's, so from identical weights and batches both give the same losses and
parameters to float32 rounding (``tests/algos/test_tqc_equivalence.py``). A configuration the
fast step does not cover (``fast_path_unsupported``: gSDE, a non-MLP extractor, another
optimizer, ...) trains through sb3-contrib's own ``train`` with the fused loss, and the reason is
logged once and kept in ``fast_path_reason``.
"""

from __future__ import annotations

import logging
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Any

import numpy as np
import sb3_contrib
import torch as th
from gymnasium import spaces
from sb3_contrib.tqc import tqc as sb3_tqc_module
from stable_baselines3.common.preprocessing import is_image_space

from sdrl_bench.algos import critic_ensemble, flat_params, onednn_mlp
from sdrl_bench.algos import matmul as matmul_lib
from sdrl_bench.algos.actor_step import (
    WrittenOutActor,
    head_stacks,
    hidden_stacks,
    relu_mlp,
    squashed_gaussian,
)
from sdrl_bench.algos.colored_noise import ColoredActionNoise
from sdrl_bench.algos.critic_ensemble import StackedCritic, polyak_update_
from sdrl_bench.algos.critic_loss import CriticLoss, actor_objective
from sdrl_bench.algos.flat_params import FlatAdam, FlatParams, adam_step
from sdrl_bench.algos.quantile_loss import quantile_huber_loss
from sdrl_bench.config.cost_names import COST_NAMES

log = logging.getLogger(__name__)


@contextmanager
def fused_quantile_loss() -> Iterator[None]:
    """Make sb3-contrib's TQC ``train`` use the fused loss while the block runs (the fallback
    path). ``train`` looks the loss up in its module's globals at each call; the swap is undone
    on exit, so plain ``sb3_contrib.TQC`` is unaffected."""
    original = sb3_tqc_module.quantile_huber_loss
    sb3_tqc_module.quantile_huber_loss = quantile_huber_loss
    try:
        yield
    finally:
        sb3_tqc_module.quantile_huber_loss = original


def fast_path_unsupported(model: sb3_contrib.TQC) -> str | None:
    """Why the stacked gradient step cannot train ``model``, or None if it can."""
    if model.use_sde:
        return "use_sde=True"
    space = model.observation_space
    if not isinstance(space, spaces.Box) or is_image_space(space):
        return f"observation space {space} (only flat Box observations)"
    extractor = type(model.actor.features_extractor).__name__
    if extractor != "FlattenExtractor":
        return f"features extractor {extractor} (only Flatten)"
    if model.policy.share_features_extractor:
        return "share_features_extractor=True"
    if model.target_update_interval != 1:
        return f"target_update_interval={model.target_update_interval}"
    if model.batch_norm_stats:
        return "batch-norm layers"
    optimizers = [model.critic.optimizer, model.actor.optimizer]
    if model.ent_coef_optimizer is not None:
        optimizers.append(model.ent_coef_optimizer)
    for reason in (
        *(flat_params.unsupported_reason(o) for o in optimizers),
        critic_ensemble.unsupported_reason(model.critic),
        critic_ensemble.unsupported_reason(model.critic_target),
    ):
        if reason is not None:
            return reason
    return None


class TQC(sb3_contrib.TQC):
    """TQC with the stacked-ensemble gradient step (falls back to sb3-contrib's, with reason).

    ``compile_loss`` (default True) runs the critic loss, forward and backward, through
    ``torch.compile`` (``critic_loss``); False keeps it eager. ``matmul`` (``"auto"``, the
    default, ``"blas"`` or ``"onednn"``) picks the library for the gradient step's products
    (``matmul``: by the CPU's instruction set); the choice in effect is ``matmul_backend``.
    All other arguments are sb3-contrib's.
    """

    fast_path_reason: str | None = None
    """Why this model trains through sb3-contrib's ``train``; None on the fast path."""

    demonstrator: Any = None
    """A ``demonstrations.Demonstrator`` acting for the first training steps, or None."""
    bc_alpha = 0.0
    """TD3+BC weighting of the actor loss on demonstration rows (``DemonstrationSpec``)."""

    continue_action_noise = False
    """Set by the runner for a ``learn`` call that continues the previous one within a segment
    between evaluations: SB3 restarts the action noise at every ``learn`` call, so without it
    training in chunks (and resuming between them) would not be the run trained in one call
    per segment."""

    matmul_backend = "blas"
    """``"blas"`` or ``"onednn"``: what ``matmul`` resolved to on this machine."""

    store_executed_action = False
    """``hyperparameters.stored_action: executed`` (``tqc_options``)."""

    cost_critic_costs: tuple[int, ...] | None = None
    """With ``hyperparameters.cost_critic``: the constrained costs (``COST_NAMES`` positions)
    a cost critic learns, whose ``lambda . Q_c`` the actor's loss pays (``cost_critic``);
    None: a plain TQC (a Lagrangian then re-prices replayed rewards)."""
    cost_critic_arch: tuple[int, ...] = (256, 256)
    cost_critics: Any = None
    """The ``cost_critic.CostCritics`` built from ``cost_critic_costs``, or None."""
    cost_multipliers: Any = None
    """The live multipliers (``DualAscent``) the actor's penalty reads, set by the registry."""

    def __init__(
        self, *args: Any, compile_loss: bool = True, matmul: str = "auto", **kwargs: Any
    ) -> None:
        self.compile_loss = compile_loss
        self.matmul = matmul
        super().__init__(*args, **kwargs)

    def _sample_action(
        self, learning_starts: int, action_noise: Any = None, n_envs: int = 1
    ) -> tuple[Any, Any]:
        """SB3's exploration, except while the demonstrator acts and, with a
        ``ColoredActionNoise``, with its correlated draws in place of the policy's white ones
        (action space [-1, 1])."""
        if self.demonstrator is not None and self.demonstrator.active(self.num_timesteps):
            action = self.demonstrator.actions(self._last_obs)
            return action, action
        if isinstance(action_noise, ColoredActionNoise) and self.num_timesteps >= learning_starts:
            action = self._colored_sample(action_noise)
            return action, action
        return super()._sample_action(learning_starts, action_noise, n_envs)

    def _store_transition(
        self,
        replay_buffer: Any,
        buffer_action: np.ndarray,
        new_obs: Any,
        reward: np.ndarray,
        dones: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        """With ``store_executed_action``, behind a safety shield, the transition is stored with
        the action the env executed (``info["executed_action"]``, in the action space's [-1, 1]
        units); otherwise (the default) with the policy's, as SB3 stores it."""
        executed = [info.get("executed_action") for info in infos]
        if self.store_executed_action and any(action is not None for action in executed):
            buffer_action = buffer_action.copy()
            for i, action in enumerate(executed):
                if action is not None:
                    buffer_action[i] = action
        super()._store_transition(replay_buffer, buffer_action, new_obs, reward, dones, infos)

    def _colored_sample(self, noise: ColoredActionNoise) -> Any:
        """``tanh(mu + sigma * eps)`` with the next correlated ``eps`` of each env."""
        obs, _ = self.policy.obs_to_tensor(self._last_obs)
        with th.no_grad():
            mean, log_std, _ = self.actor.get_action_dist_params(obs)
            eps = th.as_tensor(noise(), dtype=mean.dtype, device=mean.device)
            action = th.tanh(mean + log_std.exp() * eps)
        return action.cpu().numpy()

    def add_cost_critic(self, cost_indices: Sequence[int], net_arch: Sequence[int]) -> None:
        """Learn ``Q_c`` for ``cost_indices`` and put ``lambda . Q_c`` in the actor's loss."""
        self.cost_critic_costs = tuple(int(i) for i in cost_indices)
        self.cost_critic_arch = tuple(int(n) for n in net_arch)
        self._build_cost_critic()

    def _build_cost_critic(self) -> None:
        from sdrl_bench.algos.cost_critic import CostCritics

        if self.cost_critic_costs is None:
            self.cost_critics = None
            return
        # A loaded model's come back from the file as lists.
        self.cost_critic_costs = tuple(int(i) for i in self.cost_critic_costs)
        self.cost_critic_arch = tuple(int(n) for n in self.cost_critic_arch)
        if self.fast_path_reason is not None:
            raise ValueError(
                f"hyperparameters.cost_critic needs the fast gradient step, which does not "
                f"support {self.fast_path_reason}"
            )
        self.cost_critics = CostCritics(
            int(np.prod(self.observation_space.shape)),
            int(np.prod(self.action_space.shape)),
            self.cost_critic_costs,
            self.cost_critic_arch,
            learning_rate=float(self.lr_schedule(1.0)),
            tau=self.tau,
        ).to(self.device)
        if self.replay_buffer is not None:
            self.replay_buffer.cost_indices = list(self.cost_critic_costs)

    def _setup_model(self) -> None:
        # Here, not in ``__init__``: a load sets ``matmul`` from the file in between. A bad
        # value fails here, named, before any network is built.
        self.matmul_backend = matmul_lib.resolve(self.matmul)
        super()._setup_model()
        self._fast: _FastState | None = None
        self.fast_path_reason = fast_path_unsupported(self)
        if self.fast_path_reason is not None:
            log.warning(
                "TQC: the fast gradient step does not support %s; training with sb3-contrib's "
                "train (same maths, slower)",
                self.fast_path_reason,
            )
        self._build_cost_critic()  # a loaded model's, before its weights are set

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        state_dicts, tensors = super()._get_torch_save_params()
        if self.cost_critic_costs is not None:
            state_dicts = [*state_dicts, "cost_critics", "cost_critics.optimizer"]
        return state_dicts, tensors

    def _excluded_save_params(self) -> list[str]:
        return [
            *super()._excluded_save_params(),
            "_fast",
            "matmul_backend",  # this machine's, resolved again where the model is loaded
            "demonstrator",
            "bc_alpha",
            "continue_action_noise",
            "cost_critics",
            "cost_multipliers",
        ]

    def _setup_learn(self, *args: Any, **kwargs: Any) -> Any:
        """SB3's, except that the action noise goes on with ``continue_action_noise``."""
        noise = self.action_noise
        if self.continue_action_noise:
            self.action_noise = None  # SB3 would reset it here
        try:
            return super()._setup_learn(*args, **kwargs)
        finally:
            self.action_noise = noise

    def _bound(self) -> _FastState:
        """The flat and stacked views, (re)built when a load or ``Module.to`` replaced them."""
        if self._fast is None or not self._fast.is_bound():
            self._fast = _FastState(self)
        return self._fast

    def _actor_sample(self, obs: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        """``actor.action_log_prob(obs)``: sb3's squashed Gaussian sample and its log-density,
        with the same single standard-normal draw (``Normal.rsample``'s)."""
        actor = self.actor
        if self.matmul_backend == "onednn" and relu_mlp(actor.latent_pi):
            # The hidden layers as one oneDNN node, then both heads as one product.
            latent = onednn_mlp.ensemble_mlp(
                obs.flatten(1).float(), hidden_stacks(actor, detach=False), relu_last=True
            )
            heads = onednn_mlp.ensemble_mlp(latent[:, 0], head_stacks(actor, detach=False))
            mean, log_std = heads[:, 0].chunk(2, dim=1)
        elif self.matmul_backend == "onednn":
            latent = obs.flatten(1).float()
            for layer in actor.latent_pi:  # Linear layers through oneDNN, the others as they are
                if isinstance(layer, th.nn.Linear):
                    latent = matmul_lib.linear(latent, layer.weight, layer.bias)
                else:
                    latent = layer(latent)
            mean = matmul_lib.linear(latent, actor.mu.weight, actor.mu.bias)
            log_std = matmul_lib.linear(latent, actor.log_std.weight, actor.log_std.bias)
        else:
            latent = actor.latent_pi(obs.flatten(1).float())
            mean = actor.mu(latent)
            log_std = actor.log_std(latent)
        action, log_prob, *_ = squashed_gaussian(mean, log_std)
        return action, log_prob

    def _with_behaviour_cloning(
        self,
        actor_loss: th.Tensor,
        critic: StackedCritic,
        frozen: list[th.Tensor],
        data: Any,
        actions_pi: th.Tensor,
        n_demo: int,
    ) -> th.Tensor:
        """TD3+BC: ``alpha / mean|Q| * loss + mean((pi(s) - a)^2)`` over the demonstration rows
        (the first ``n_demo`` of the batch)."""
        with th.no_grad():
            q = critic.forward(data.observations, actions_pi.detach(), frozen)
            scale = self.bc_alpha / q.abs().mean().clamp_min(1e-6)
        imitation = ((actions_pi[:n_demo] - data.actions[:n_demo]) ** 2).mean()
        return scale * actor_loss + imitation

    def train(self, gradient_steps: int, batch_size: int = 64) -> None:
        if self.fast_path_reason is not None:
            with fused_quantile_loss():
                super().train(gradient_steps, batch_size)
            return
        fast = self._bound()
        critic, target = fast.critic, fast.target
        self.policy.set_training_mode(True)
        optimizers = [self.actor.optimizer, self.critic.optimizer]
        if self.ent_coef_optimizer is not None:
            optimizers.append(self.ent_coef_optimizer)
        self._update_learning_rate(optimizers)

        n_target = (
            self.critic.quantiles_total - self.top_quantiles_to_drop_per_net * critic.n_critics
        )
        actor_params = fast.actor.params
        # Per step: ent_coef, ent_coef_loss, critic loss, actor loss; read once at the end.
        losses: list[th.Tensor] = []
        cost_losses: list[th.Tensor] = []
        zero = th.zeros(())
        for _ in range(gradient_steps):
            data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)  # type: ignore[union-attr]
            discounts = data.discounts if data.discounts is not None else self.gamma
            n_demo = getattr(self.replay_buffer, "last_demonstration_rows", 0)
            # The actor update without autograd, unless behaviour cloning joins its loss.
            costs = self.cost_critics
            autograd = (self.bc_alpha and n_demo) or costs is not None
            written = fast.written_actor if not autograd else None
            if written is not None:
                sample = written.sample(data.observations)
                actions_pi, log_prob = sample.action, sample.log_prob
            else:
                actions_pi, log_prob = self._actor_sample(data.observations)
            log_prob = log_prob.reshape(-1, 1)

            if self.ent_coef_optimizer is not None and self.log_ent_coef is not None:
                ent_coef = th.exp(self.log_ent_coef.detach())
                # The gradient of -(log alpha * (log_prob + target).detach()).mean().
                drive = (log_prob.detach() + self.target_entropy).mean()
                ent_coef_loss = -(self.log_ent_coef.detach() * drive).squeeze()
                adam_step(self.ent_coef_optimizer, [(-drive).reshape(self.log_ent_coef.shape)])
            else:
                ent_coef, ent_coef_loss = self.ent_coef_tensor, zero

            with th.no_grad():
                next_actions, next_log_prob = self._actor_sample(data.next_observations)
                next_quantiles = target.forward(data.next_observations, next_actions)
                # The n_target smallest quantiles. sb3-contrib sorts and cuts; the loss sums
                # over target quantiles, so their order does not matter, and an unsorted
                # selection is 2-3 times faster than a sort on a CPU.
                next_quantiles, _ = th.topk(
                    next_quantiles.reshape(batch_size, -1), n_target, largest=False, sorted=False
                )
                target_q = next_quantiles - ent_coef * next_log_prob.reshape(-1, 1)
                target_q = data.rewards + (1 - data.dones) * discounts * target_q
                target_q = target_q.unsqueeze(1)

            critic_loss, grads = fast.critic_loss.value_and_grads(
                critic.tensors, data.observations, data.actions, target_q
            )
            fast.critic_adam.step(grads)
            if costs is not None:
                cost_losses.append(
                    costs.td_step(
                        data.observations,
                        data.actions,
                        self.replay_buffer.last_cost_returns,  # type: ignore[union-attr]
                        data.next_observations,
                        next_actions,
                        data.dones,
                        discounts,
                    )
                )

            # Through the updated critics, with their weights detached: only the gradient
            # with respect to the actions is computed.
            frozen = [t.detach() for t in critic.tensors]
            if written is not None:
                actor_loss, by_param = written.loss_and_grads(
                    sample, critic, frozen, data.observations, ent_coef
                )
                actor_grads = [by_param[p] for p in actor_params]
            else:
                actor_loss = actor_objective(
                    critic, frozen, data.observations, actions_pi, log_prob, ent_coef
                )
                if self.bc_alpha and n_demo:
                    actor_loss = self._with_behaviour_cloning(
                        actor_loss, critic, frozen, data, actions_pi, n_demo
                    )
                if costs is not None:
                    actor_loss = actor_loss + costs.penalty(
                        data.observations, actions_pi, self._cost_lambda()
                    )
                actor_grads = list(th.autograd.grad(actor_loss, actor_params))
                actor_loss = actor_loss.detach()
            fast.actor_adam.step(actor_grads)
            losses += [ent_coef.squeeze(), ent_coef_loss, critic_loss, actor_loss]

            polyak_update_(target, critic, self.tau)
            if costs is not None:
                costs.polyak()

        self._n_updates += gradient_steps
        if cost_losses:
            self.logger.record("train/cost_critic_loss", th.stack(cost_losses).mean().item())
        means = th.stack(losses).view(gradient_steps, 4).mean(dim=0).tolist()
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/ent_coef", means[0])
        self.logger.record("train/actor_loss", means[3])
        self.logger.record("train/critic_loss", means[2])
        if self.ent_coef_optimizer is not None:
            self.logger.record("train/ent_coef_loss", means[1])

    def _cost_lambda(self) -> th.Tensor:
        """The live multipliers of the cost critic's costs (zeros before any are attached)."""
        assert self.cost_critic_costs is not None
        values = (
            np.zeros(len(COST_NAMES))
            if self.cost_multipliers is None
            else np.asarray(self.cost_multipliers.values)
        )
        return th.as_tensor(values[list(self.cost_critic_costs)], dtype=th.float32)


class _FastState:
    """The views the fast step works on: stacked critics, flat actor, their Adams."""

    def __init__(self, model: TQC) -> None:
        products = model.matmul_backend
        self.critic = StackedCritic(model.critic, products)
        self.target = StackedCritic(model.critic_target, products)
        self.critic_loss = CriticLoss(self.critic, compiled=model.compile_loss)
        self.critic_adam = FlatAdam(
            model.critic.optimizer,
            self.critic.params,
            list(model.critic.parameters()),
            segments=self.critic.tensors,
        )
        actor = model.actor
        self.actor = FlatParams(
            [
                (module, name)
                for module in actor.modules()
                for name, _ in module.named_parameters(recurse=False)
            ]
        )
        self.actor_adam = FlatAdam(actor.optimizer, self.actor, list(actor.parameters()))
        self.written_actor: WrittenOutActor | None = None
        """The actor update without autograd, where the critic update has none either
        (oneDNN critics) and the actor's hidden layers are ReLU MLPs."""
        if self.critic_loss.written_out and relu_mlp(actor.latent_pi):
            self.written_actor = WrittenOutActor(actor)

    def is_bound(self) -> bool:
        return (
            self.critic.is_bound()
            and self.target.is_bound()
            and self.actor.is_bound()
            and self.critic_adam.is_bound()
            and self.actor_adam.is_bound()
        )
