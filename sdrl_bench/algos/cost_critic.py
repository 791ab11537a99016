"""Cost critics for the off-policy Lagrangian: ``Q_c(s, a)``, one output per constrained cost.

The off-policy Lagrangians people use (OmniSafe's SAC-Lag, FSRL's) learn the expected
discounted cost of the policy with a critic of its own, and the actor maximises
``Q_r - lambda . Q_c`` (with SAC's entropy term). The multipliers come from the measured episode
costs on a slower clock than the gradient steps (``lagrange``, ``callbacks``): off-policy
multipliers updated every step diverge, as users of those libraries report.

``CostCritic`` is a plain MLP on ``(observation, action)`` with one output per constrained cost
(LayerNorm after each hidden layer, as ``tqc``'s critics have); ``CostCritics`` holds it, its
Polyak target and its Adam, and takes one TD step per gradient step on the replay buffer's
n-step discounted cost returns (``buffers.CostReplayBuffer.last_cost_returns``) with the reward
critic's discounts and next actions. Everything is torch autograd: no hand-written gradient.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch as th
from torch import nn


class CostCritic(nn.Module):
    """``Q_c(s, a)``: expected discounted event steps, one column per constrained cost."""

    def __init__(
        self, obs_dim: int, action_dim: int, n_costs: int, net_arch: Sequence[int]
    ) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        width = obs_dim + action_dim
        for size in net_arch:
            layers += [nn.Linear(width, size), nn.LayerNorm(size), nn.ReLU()]
            width = size
        layers.append(nn.Linear(width, n_costs))
        self.net = nn.Sequential(*layers)

    def forward(self, observations: th.Tensor, actions: th.Tensor) -> th.Tensor:
        return self.net(th.cat([observations, actions], dim=1))


class CostCritics(nn.Module):
    """The cost critic, its target and its optimiser, and the TD step that trains them.

    ``cost_indices``: positions in ``COST_NAMES`` of the constrained costs (the multipliers'
    active ones), in the order of the critic's outputs."""

    def __init__(
        self,
        obs_dim: int,
        action_dim: int,
        cost_indices: Sequence[int],
        net_arch: Sequence[int],
        learning_rate: float,
        tau: float,
    ) -> None:
        super().__init__()
        self.cost_indices = [int(i) for i in cost_indices]
        self.tau = tau
        n = len(self.cost_indices)
        self.critic = CostCritic(obs_dim, action_dim, n, net_arch)
        self.target = CostCritic(obs_dim, action_dim, n, net_arch)
        self.target.load_state_dict(self.critic.state_dict())
        self.target.requires_grad_(False)
        self.optimizer = th.optim.Adam(self.critic.parameters(), lr=learning_rate)

    def td_step(
        self,
        observations: th.Tensor,
        actions: th.Tensor,
        cost_returns: th.Tensor,
        next_observations: th.Tensor,
        next_actions: th.Tensor,
        dones: th.Tensor,
        discounts: th.Tensor | float,
    ) -> th.Tensor:
        """One Adam step on the squared TD error; returns the loss (detached)."""
        with th.no_grad():
            next_q = self.target(next_observations, next_actions)
            target = cost_returns + (1 - dones) * discounts * next_q
        loss = nn.functional.mse_loss(self.critic(observations, actions), target)
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        self.optimizer.step()
        return loss.detach()

    def penalty(
        self, observations: th.Tensor, actions: th.Tensor, multipliers: th.Tensor
    ) -> th.Tensor:
        """``mean(lambda . Q_c(s, a))`` over the batch, differentiable in ``actions``."""
        return (self.critic(observations, actions) * multipliers).sum(dim=1).mean()

    def polyak(self) -> None:
        with th.no_grad():
            for target, source in zip(
                self.target.parameters(), self.critic.parameters(), strict=True
            ):
                target.mul_(1 - self.tau).add_(source, alpha=self.tau)
