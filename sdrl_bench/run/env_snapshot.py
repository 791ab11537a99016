"""The training env's episode in progress, kept in a checkpoint so a resumed run continues it.

SB3 wraps the runner's env as ``DummyVecEnv([Monitor(env)])``; ``env`` is our ``SdrlEnv``,
possibly inside the contact and SSM shields or the on-policy Lagrangian penalty. ``capture``
walks that chain and records every layer's episode state (the simulator's physics and fields,
the env's step count and generator, the shields' memory, the Monitor's episode so far);
``restore`` puts it into the chain of a freshly built env. A chain with a layer this module
does not know cannot be captured (``capture`` returns None): the runner then falls back to
starting a new episode at the resume, and says so in ``run.json``, rather than continue from
a partial state.
"""

from __future__ import annotations

from typing import Any

from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

from sdrl_bench.algos.sb3 import LagrangianPenalty
from sdrl_bench.envs.contact_shield import ContactShield
from sdrl_bench.envs.env import SdrlEnv
from sdrl_bench.envs.hold import HoldHeightBonus
from sdrl_bench.envs.joint_speed_shield import JointSpeedShield
from sdrl_bench.envs.proximity import ProximityPenalty
from sdrl_bench.envs.saute import SauteBudget
from sdrl_bench.envs.shield import SsmShield

FORMAT = 1
"""Version of the snapshot layout (a checkpoint with another is not restored exactly)."""

_MONITOR_FIELDS = ("rewards", "needs_reset", "episode_returns", "episode_lengths", "total_steps")
"""The Monitor's episode bookkeeping (its wall-clock fields are not part of a run's result)."""


_CHECKPOINTED = (
    Monitor,
    SsmShield,
    ContactShield,
    JointSpeedShield,
    SauteBudget,
    ProximityPenalty,
    HoldHeightBonus,
    LagrangianPenalty,
)
"""The wrappers whose state a checkpoint holds (``_state``)."""


def _layers(vec_env: Any) -> list[Any] | None:
    """The wrappers from the outside in, ending with the ``SdrlEnv``; None if unknown."""
    if not isinstance(vec_env, DummyVecEnv) or vec_env.num_envs != 1:
        return None
    chain, env = [], vec_env.envs[0]
    while True:
        chain.append(env)
        if type(env) is SdrlEnv:
            return chain
        if type(env) not in _CHECKPOINTED:
            return None
        env = env.env


def _state(layer: Any) -> Any:
    if type(layer) is Monitor:
        return {name: _copy(getattr(layer, name)) for name in _MONITOR_FIELDS}
    if type(layer) in (LagrangianPenalty, ProximityPenalty, HoldHeightBonus):
        return None  # stateless (the Lagrangian's multipliers are checkpointed with the run)
    return layer.get_state()  # SdrlEnv, the shields, SauteBudget


def _copy(value: Any) -> Any:
    return list(value) if isinstance(value, list) else value


def capture(vec_env: Any) -> dict[str, Any] | None:
    """The episode state of every layer of ``vec_env``'s one env, or None if it has a layer
    whose state this module cannot see."""
    chain = _layers(vec_env)
    if chain is None:
        return None
    return {
        "format": FORMAT,
        "layers": [[type(layer).__name__, _state(layer)] for layer in chain],
    }


def restore(vec_env: Any, snapshot: dict[str, Any]) -> str | None:
    """Put ``snapshot`` into ``vec_env``'s chain; None on success, else why it cannot be (the
    chain differs, another format): then nothing was changed."""
    chain = _layers(vec_env)
    if chain is None:
        return "the training env has a wrapper whose state is not checkpointed"
    if snapshot.get("format") != FORMAT:
        return f"snapshot format {snapshot.get('format')} (this version reads {FORMAT})"
    names = [type(layer).__name__ for layer in chain]
    saved = [name for name, _ in snapshot["layers"]]
    if names != saved:
        return f"the training env's wrappers changed ({' > '.join(saved)} -> {' > '.join(names)})"
    for layer, (_, state) in zip(chain, snapshot["layers"], strict=True):
        if type(layer) is Monitor:
            for name in _MONITOR_FIELDS:
                setattr(layer, name, _copy(state[name]))
        elif type(layer) not in (LagrangianPenalty, ProximityPenalty, HoldHeightBonus):
            layer.set_state(state)
    return None
