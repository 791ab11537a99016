"""The Stable-Baselines3 learner families: our fast TQC (off-policy, multipliers applied to
replayed transitions) and SB3's PPO (on-policy, multipliers applied at collection).

Each function imports torch and SB3 when called, so the registry stays light.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from sdrl_bench.algos import tqc_options
from sdrl_bench.algos.lagrange import DualAscent
from sdrl_bench.config.baseline import BaselineSpec
from sdrl_bench.config.cost_names import COST_NAMES


class LagrangianPenalty(gym.Wrapper):
    """``r - lambda . c`` at collection time, for on-policy learners (PPO-Lagrangian), whose
    data is used once, under the multipliers of the rollout that collected it."""

    def __init__(self, env: gym.Env, multipliers: DualAscent) -> None:
        super().__init__(env)
        self.multipliers = multipliers

    def step(self, action):  # type: ignore[no-untyped-def]
        obs, reward, terminated, truncated, info = self.env.step(action)
        penalty = float(np.dot(self.multipliers.values, info["cost"]))
        return obs, float(reward) - penalty, terminated, truncated, info


def plain(value: Any) -> Any:
    """Specs hold tuples (frozen); SB3 wants lists (``net_arch``)."""
    if isinstance(value, tuple):
        return [plain(v) for v in value]
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    return value


def build_tqc(baseline: BaselineSpec, env: Any, seed: int, multipliers: DualAscent | None) -> Any:
    from sdrl_bench.algos.buffers import CostReplayBuffer
    from sdrl_bench.algos.tqc import TQC

    options, params = tqc_options.split(plain(dict(baseline.hyperparameters)))
    noise = _colored_noise(options.noise_color, env, seed)
    if noise is not None:
        params["action_noise"] = noise
    model = TQC(
        _tqc_policy(options.critic_layer_norm),
        env,
        seed=seed,
        verbose=0,
        replay_buffer_class=CostReplayBuffer,
        replay_buffer_kwargs={
            "n_costs": len(COST_NAMES),
            "n_steps": options.n_steps,
            "gamma": float(params.get("gamma", 0.99)),
        },
        **params,
    )
    model.store_executed_action = options.stored_action == "executed"
    if options.cost_critic:
        if multipliers is None:
            raise TypeError("cost_critic: true needs a constraint (lagrangian or pid)")
        arch = (params.get("policy_kwargs") or {}).get("net_arch", (256, 256))
        model.add_cost_critic(np.flatnonzero(multipliers.active), arch)
    tqc_attach_multipliers(model, multipliers)
    model.replay_buffer.reward_scale = options.reward_scale
    return model


def _tqc_policy(critic_layer_norm: bool) -> Any:
    """sb3-contrib's ``MlpPolicy``, or with ``critic_layer_norm`` our ``LayerNormTQCPolicy``."""
    if not critic_layer_norm:
        return "MlpPolicy"
    from sdrl_bench.algos.layer_norm import LayerNormTQCPolicy

    return LayerNormTQCPolicy


def _colored_noise(beta: float, env: Any, seed: int) -> Any:
    """``hyperparameters.noise_color``: colored exploration noise (``colored_noise``) with
    power-spectrum exponent ``beta``; None for 0, SB3's white-noise sampling."""
    if beta == 0:
        return None
    from sdrl_bench.algos.colored_noise import ColoredActionNoise

    return ColoredActionNoise(
        beta,
        action_dim=int(np.prod(env.action_space.shape)),
        sequence_steps=_horizon_steps(env),
        n_envs=getattr(env, "num_envs", 1),
        # A stream of its own: the warm-up's uniform actions draw from ``seed`` itself.
        seed=int(np.random.SeedSequence([seed, 1]).generate_state(1)[0]),
    )


def _horizon_steps(env: Any) -> int:
    """The episode horizon of our task env inside SB3's vector env (1000 when not ours)."""
    try:
        spec = env.get_attr("task_spec")[0] if hasattr(env, "get_attr") else env.task_spec
    except AttributeError:
        return 1000
    return int(spec.sim.horizon_steps)


def describe_tqc(model: Any) -> dict[str, Any]:
    """Our TQC's step on this machine: the products' library, the gradient step's path and
    how its critic loss ran (compiled, eager, or eager after a failed compilation)."""
    fast = getattr(model, "_fast", None)
    return {  # getattr: benchmarks/train_speed.py puts stock sb3-contrib's TQC in its place
        "matmul": getattr(model, "matmul_backend", None),
        "fast_path_unsupported": getattr(model, "fast_path_reason", None),
        **({"critic_loss": fast.critic_loss.path} if fast is not None else {}),
    }


def tqc_continue_segment(model: Any, continuing: bool) -> None:
    """SB3 restarts the action noise at every ``learn`` call; within a segment ours goes on."""
    model.continue_action_noise = continuing


def tqc_attach_multipliers(model: Any, multipliers: DualAscent | None) -> None:
    """The multipliers price the cost critic's ``Q_c`` in the actor's loss where the model has
    one, else the replayed transitions' rewards."""
    if getattr(model, "cost_critic_costs", None) is not None:
        model.cost_multipliers = multipliers
        model.replay_buffer.multipliers = None
    else:
        model.replay_buffer.multipliers = multipliers


def tqc_compute(hyperparameters: dict[str, Any]) -> str:
    """``matmul blas (auto on AuthenticAMD family 25 model 1, avx2 (x86_64))``."""
    from sdrl_bench.algos.matmul import resolve
    from sdrl_bench.config.cpu import this_cpu

    choice = str(hyperparameters.get("matmul", "auto"))
    return f"matmul {resolve(choice)} ({choice} on {this_cpu().label})"


def load_tqc(path: str, env: Any, multipliers: DualAscent | None) -> Any:
    from sdrl_bench.algos.tqc import TQC

    return TQC.load(path, env=env)


def _penalised(env: Any, multipliers: DualAscent | None) -> Any:
    return env if multipliers is None else LagrangianPenalty(env, multipliers)


def build_ppo(baseline: BaselineSpec, env: Any, seed: int, multipliers: DualAscent | None) -> Any:
    from stable_baselines3 import PPO

    params = plain(dict(baseline.hyperparameters))
    return PPO("MlpPolicy", _penalised(env, multipliers), seed=seed, verbose=0, **params)


def load_ppo(path: str, env: Any, multipliers: DualAscent | None) -> Any:
    from stable_baselines3 import PPO

    return PPO.load(path, env=_penalised(env, multipliers))


def tqc_actor(model: Any) -> Any:
    """The squashed-Gaussian actor's mean: ``tanh(mu(obs))``, what ``predict(deterministic=True)``
    returns (the action space is [-1, 1], so SB3 applies no rescaling)."""
    import torch

    class DeterministicActor(torch.nn.Module):
        def __init__(self, actor: Any) -> None:
            super().__init__()
            self.actor = actor

        def forward(self, observation: torch.Tensor) -> torch.Tensor:
            return self.actor(observation, deterministic=True)

    return DeterministicActor(model.actor).eval()


def ppo_actor(model: Any) -> Any:
    """The Gaussian policy's mean, clipped to [-1, 1] as ``predict`` clips it."""
    import torch

    class DeterministicPolicy(torch.nn.Module):
        def __init__(self, policy: Any) -> None:
            super().__init__()
            self.policy = policy

        def forward(self, observation: torch.Tensor) -> torch.Tensor:
            action = self.policy._predict(observation, deterministic=True)
            return torch.clamp(action, -1.0, 1.0)

    return DeterministicPolicy(model.policy).eval()
