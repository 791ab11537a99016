"""TQC critics with LayerNorm after each hidden layer (``hyperparameters.critic_layer_norm``).

Each critic MLP becomes ``Linear -> LayerNorm -> ReLU`` per hidden layer, then the output
``Linear`` (SB3's ``create_mlp`` with ``post_linear_modules=[nn.LayerNorm]``). Why: a grasp is
worth 5-10 per step against about -0.1 before it, so once the learner finds grasps its
quantile targets jump by two orders of magnitude; unnormalised hidden features then grow with
them and drag the values of the states that never grasped. Normalising the critics' hidden
layers keeps their features bounded (Ball et al. 2023, "Efficient Online Reinforcement Learning
with Offline Data" (RLPD): LayerNorm critics stop the value extrapolation that breaks
off-policy learners; Nauman et al. 2024, BRO). The actor is unchanged.

The saved model names this module's policy class, so it loads through SB3's ``load`` wherever
``sdrl_bench`` is importable (not in a bare sb3-contrib install). Our fast gradient step runs
it through the stacked ensemble (``critic_ensemble``), the same maths as sb3-contrib's loop.
"""

from __future__ import annotations

from typing import Any

from sb3_contrib.tqc.policies import Critic, TQCPolicy
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor, create_mlp
from torch import nn


class LayerNormCritic(Critic):
    """sb3-contrib's TQC ``Critic`` with ``nn.LayerNorm`` between each hidden ``Linear`` and
    its activation; same arguments, same ``forward``."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        features_dim: int = kwargs["features_dim"]
        in_dim = features_dim + get_action_dim(self.action_space)
        for i in range(self.n_critics):
            net = nn.Sequential(
                *create_mlp(
                    in_dim,
                    self.n_quantiles,
                    kwargs["net_arch"],
                    kwargs.get("activation_fn", nn.ReLU),
                    post_linear_modules=[nn.LayerNorm],
                )
            )
            self.add_module(f"qf{i}", net)  # replaces the plain MLP of the same name
            self.q_networks[i] = net


class LayerNormTQCPolicy(TQCPolicy):
    """``TQCPolicy`` whose critics (current and target) are ``LayerNormCritic``."""

    def make_critic(self, features_extractor: BaseFeaturesExtractor | None = None) -> Critic:
        critic_kwargs = self._update_features_extractor(self.critic_kwargs, features_extractor)
        return LayerNormCritic(**critic_kwargs).to(self.device)
