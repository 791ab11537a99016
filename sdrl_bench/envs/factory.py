"""The env a baseline acts in: the task env, behind the baseline's safety shield if it has one.

Training, evaluation, ``eval`` of a saved policy and ``verify`` all build their env here, so a
shielded baseline is never scored without its shield.
"""

from __future__ import annotations

import importlib
from typing import Any

from sdrl_bench.config.baseline import BaselineSpec, shields_on

SHIELDS = (
    ("joint_speed", "sdrl_bench.envs.joint_speed_shield", "JointSpeedShield"),
    ("ssm", "sdrl_bench.envs.shield", "SsmShield"),
    ("contact", "sdrl_bench.envs.contact_shield", "ContactShield"),
)
"""Each shield (name, module, class), innermost first: the contact shield filters a command
first, the SSM shield after it, so what SSM lets through runs (a contact shield's brake
included: its step back would otherwise move an arm SSM stopped); the joint-speed shield, last,
only shortens a step the safety layer would refuse. Imported on use (MuJoCo-heavy)."""


def baseline_env(task: str, baseline: BaselineSpec | dict[str, Any], **kwargs: Any) -> Any:
    """``sdrl_bench.make(task, reward=<the baseline's>, **kwargs)``, shielded as it says.

    ``baseline`` may be the spec or its recorded dump (a results file's provenance)."""
    import sdrl_bench

    fields = baseline.model_dump() if isinstance(baseline, BaselineSpec) else baseline
    env = sdrl_bench.make(task, reward=fields["reward"], **kwargs)
    has_person = env.unwrapped.task_spec.safety.ssm is not None
    names = shields_on(fields.get("shield"), has_person)
    for name, module, cls in SHIELDS:
        if name in names:
            env = getattr(importlib.import_module(module), cls)(env)
    if fields.get("proximity") is not None and has_person:  # outside the shields: executed
        from sdrl_bench.config.baseline import ProximitySpec
        from sdrl_bench.envs.proximity import ProximityPenalty

        env = ProximityPenalty(env, ProximitySpec.model_validate(fields["proximity"]))
    if fields.get("hold") is not None:  # outside the shields: the cube where it was held
        from sdrl_bench.config.baseline import HoldSpec
        from sdrl_bench.envs.hold import HoldHeightBonus

        env = HoldHeightBonus(env, HoldSpec.model_validate(fields["hold"]))
    if fields.get("saute") is not None:  # outermost: the budget counts what was executed
        from sdrl_bench.config.baseline import SauteSpec
        from sdrl_bench.config.loading import lists_to_tuples
        from sdrl_bench.envs.saute import SauteBudget

        env = SauteBudget(env, SauteSpec.model_validate(lists_to_tuples(fields["saute"])))
    return env


def observation_layout(env: Any) -> list[dict[str, Any]]:
    """The named blocks of the observation ``env`` gives a policy: the task's, then any a
    wrapper appends (Sauté's remaining budget)."""
    layout = list(env.unwrapped.task.observation_layout())
    for layer in reversed(_wrappers(env)):  # inside out, as the blocks are appended
        if hasattr(layer, "observation_block"):
            layout.append(layer.observation_block(int(layout[-1]["stop"])))
    return layout


def _wrappers(env: Any) -> list[Any]:
    """The gymnasium wrappers around ``env``'s task env, from the outside in."""
    layers = []
    while hasattr(env, "env"):
        layers.append(env)
        env = env.env
    return layers


def shield_record(env: Any) -> dict[str, Any] | None:
    """``provenance.shield`` of a run or evaluation: each shield around ``env`` (outside in),
    with its version and parameters; None for an unshielded env."""
    from sdrl_bench.envs.shield_base import Shield

    layers = [layer.record() for layer in _wrappers(env) if isinstance(layer, Shield)]
    return {"layers": layers} if layers else None
