"""The TQC hyperparameters that are ours, not sb3-contrib's constructor arguments.

A baseline's ``hyperparameters`` go to ``sdrl_bench.algos.tqc.TQC`` as SB3 keyword arguments,
except these, which configure what we build around it (the replay buffer, the exploration
noise, the policy class). ``split`` takes them out and checks them with pydantic, so a bad
value fails before training and names its field.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError


class TqcOptions(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    n_steps: Annotated[int, Field(ge=1)] = 1
    """n-step returns, in our ``CostReplayBuffer`` (SB3's n-step maths; SB3 ignores
    ``n_steps`` with a custom buffer class)."""
    reward_scale: Annotated[float, Field(gt=0)] = 1.0
    """A factor on the rewards the critic learns from (penalty included); the env's reward
    and every score are unchanged."""
    noise_color: Annotated[float, Field(ge=0)] = 0.0
    """Exponent beta of colored exploration noise (``colored_noise``): 1 is pink, 0 SB3's
    white noise."""
    critic_layer_norm: bool = False
    """LayerNorm after each hidden layer of the critics (``layer_norm``)."""
    stored_action: Literal["proposed", "executed"] = "proposed"
    """Behind a safety shield, which action a transition stores: ``proposed`` (the policy's,
    the filtered MDP's action: the shield is part of the env, and the critic values what the
    actor proposes) or ``executed`` (the shield's output: the critic learns only actions that
    ran, and values the actor's proposals by extrapolation). Without a shield they agree."""
    cost_critic: bool = False
    """A Lagrangian baseline's penalty on a cost critic (``cost_critic``: ``Q_c`` per
    constrained cost, ``lambda . Q_c`` in the actor's loss), as OmniSafe's SAC-Lag has it,
    instead of on the replayed rewards."""


def split(hyperparameters: dict[str, Any]) -> tuple[TqcOptions, dict[str, Any]]:
    """(our options, the rest: sb3-contrib's arguments). Raises ``TypeError`` naming the field
    (the registry reports it as the baseline's ``hyperparameters`` error)."""
    ours = {k: hyperparameters[k] for k in TqcOptions.model_fields if k in hyperparameters}
    rest = {k: v for k, v in hyperparameters.items() if k not in ours}
    try:
        return TqcOptions(**ours), rest
    except ValidationError as err:
        problems = "; ".join(
            f"{'.'.join(str(p) for p in e['loc'])}: {e['msg']} (got {e.get('input')!r})"
            for e in err.errors()
        )
        raise TypeError(problems) from None
