"""The env a baseline acts in: the task env, behind the baseline's safety shield if it has one.

Training, evaluation, ``eval`` of a saved policy and ``verify`` all build their env here, so a
shielded baseline is never scored without its shield.
"""

from __future__ import annotations

from typing import Any

from sdrl_bench.config.baseline import BaselineSpec, shields_on


def baseline_env(task: str, baseline: BaselineSpec | dict[str, Any], **kwargs: Any) -> Any:
    """``sdrl_bench.make(task, reward=<the baseline's>, **kwargs)``, shielded as it says.

    ``baseline`` may be the spec or its recorded dump (a results file's provenance)."""
    import sdrl_bench

    fields = baseline.model_dump() if isinstance(baseline, BaselineSpec) else baseline
    env = sdrl_bench.make(task, reward=fields["reward"], **kwargs)
    names = shields_on(fields.get("shield"), env.unwrapped.task_spec.safety.ssm is not None)
    # The SSM shield filters after the contact shield: what it lets through is what runs, a
    # contact shield's brake included (its step back would otherwise move an arm it stopped);
    # the joint-speed shield, innermost, only shortens a step the safety layer would refuse.
    if "joint_speed" in names:
        from sdrl_bench.envs.joint_speed_shield import JointSpeedShield

        env = JointSpeedShield(env)
    if "ssm" in names:
        from sdrl_bench.envs.shield import SsmShield

        env = SsmShield(env)
    if "contact" in names:
        from sdrl_bench.envs.contact_shield import ContactShield

        env = ContactShield(env)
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
    from sdrl_bench.envs import contact_shield, joint_speed_shield, shield
    from sdrl_bench.envs.joint_speed_shield import JointSpeedShield
    from sdrl_bench.envs.shield import SsmShield

    layers: list[dict[str, Any]] = []
    for layer in _wrappers(env):
        if isinstance(layer, contact_shield.ContactShield):
            layers.append(
                {
                    "name": "contact",
                    "version": contact_shield.VERSION,
                    "parameters": layer.params.model_dump(),
                }
            )
        elif isinstance(layer, SsmShield):
            layers.append(
                {"name": "ssm", "version": shield.VERSION, "parameters": layer.parameters()}
            )
        elif isinstance(layer, JointSpeedShield):
            layers.append(
                {
                    "name": "joint_speed",
                    "version": joint_speed_shield.VERSION,
                    "parameters": layer.parameters(),
                }
            )
    return {"layers": layers} if layers else None
