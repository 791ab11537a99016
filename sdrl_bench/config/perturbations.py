"""Sim-to-real perturbations: named, range-checked changes of a task spec for robustness tests.

A perturbation is not a patch of the simulator: it is a set of task-spec overrides (fields that
hold their nominal value in every shipped task), so a perturbed evaluation has its own spec hash,
is as deterministic as the nominal one, and its results file says what was changed
(``run.perturbation``). ``sdrl-bench eval RUN --perturb friction=0.5,latency=1`` applies any
combination; ``sdrl-bench robustness RUN… --suite standard`` runs ``SUITES["standard"]``.

| name | value | what changes |
|---|---|---|
| ``friction`` | factor | table and cube friction (all three coefficients) |
| ``cube_mass`` | factor | cube density, hence its mass |
| ``servo_gain`` | factor | arm servo stiffness (the damping ratio is kept) |
| ``latency`` | control steps | actions execute this many steps late |
| ``obs_noise`` | m | Gaussian noise, this standard deviation, on every observed position |

The disturbance variants (``*_disturbed`` tasks) are the suite's last row, as the paper's test.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from sdrl_bench.config.loading import SpecError

ROBOSUITE_CUBE_FRICTION = (1.0, 0.005, 0.0001)
"""robosuite's ``BoxObject`` default, the cube's friction when the spec leaves it unset."""


@dataclass(frozen=True)
class Perturbation:
    name: str
    unit: str
    low: float
    """Smallest allowed value (exclusive when ``low_open``)."""
    high: float
    low_open: bool
    overrides: Callable[[Any, float], dict[str, Any]]
    """``(task spec, value) -> dotted task-spec overrides``."""
    integer: bool = False

    def check(self, value: float, spec: Any) -> None:
        high = spec.sim.horizon_steps - 1 if self.name == "latency" else self.high
        below = value <= self.low if self.low_open else value < self.low
        if below or value > high or (self.integer and value != int(value)):
            bound = "(" if self.low_open else "["
            kind = "a whole number in " if self.integer else ""
            raise SpecError(
                f"perturbation {self.name}={value:g}: must be {kind}{bound}{self.low:g}, "
                f"{high:g}] ({self.unit})"
            )


def _scaled(values: tuple[float, ...], factor: float) -> tuple[float, ...]:
    return tuple(v * factor for v in values)


def _friction(spec: Any, factor: float) -> dict[str, Any]:
    cube = spec.scene.cube_friction or ROBOSUITE_CUBE_FRICTION
    return {
        "scene.table_friction": _scaled(spec.scene.table_friction, factor),
        "scene.cube_friction": _scaled(cube, factor),
    }


PERTURBATIONS: dict[str, Perturbation] = {
    p.name: p
    for p in (
        Perturbation("friction", "factor", 0.0, 10.0, True, _friction),
        Perturbation(
            "cube_mass",
            "factor",
            0.0,
            10.0,
            True,
            lambda spec, f: {"scene.cube_density_kg_m3": spec.scene.cube_density_kg_m3 * f},
        ),
        Perturbation(
            "servo_gain",
            "factor",
            0.0,
            2.0,
            True,
            lambda spec, f: {"control.arm_kp": _scaled(spec.control.arm_kp, f)},
        ),
        Perturbation(
            "latency",
            "control steps",
            0.0,
            1e9,
            False,
            lambda spec, steps: {"control.action_latency_steps": int(steps)},
            integer=True,
        ),
        Perturbation(
            "obs_noise",
            "m",
            0.0,
            0.05,
            False,
            lambda spec, sigma: {"randomisation.position_noise_m": float(sigma)},
        ),
    )
}
DISTURBED = "disturbed"
"""The suite row evaluated on the task's ``*_disturbed`` variant."""
SUITES: dict[str, tuple[tuple[str, float | None], ...]] = {
    "standard": (
        ("friction", 0.5),
        ("friction", 2.0),
        ("cube_mass", 0.5),
        ("cube_mass", 3.0),
        ("servo_gain", 0.7),
        ("latency", 1),
        ("latency", 2),
        ("obs_noise", 0.002),
        ("obs_noise", 0.005),
        (DISTURBED, None),
    ),
}


def parse_perturbations(text: str) -> dict[str, float]:
    """``"friction=0.5,latency=1"`` -> ``{"friction": 0.5, "latency": 1.0}``; unknown names
    list the valid ones."""
    parsed: dict[str, float] = {}
    for part in filter(None, (p.strip() for p in text.split(","))):
        name, sep, value = part.partition("=")
        if name not in PERTURBATIONS:
            raise SpecError(f"unknown perturbation {name!r}; valid: {', '.join(PERTURBATIONS)}")
        try:
            parsed[name] = float(value) if sep else float("nan")
        except ValueError:
            raise SpecError(f"perturbation {name}: {value!r} is not a number") from None
        if parsed[name] != parsed[name]:
            raise SpecError(f"perturbation {name} needs a value: {name}=VALUE")
    if not parsed:
        raise SpecError("--perturb needs NAME=VALUE[,NAME=VALUE...]")
    return parsed


def perturbation_overrides(spec: Any, perturbations: dict[str, float]) -> dict[str, Any]:
    """The task-spec overrides of ``perturbations`` on ``spec``; every value is range-checked
    first, so a bad one fails before any episode runs."""
    overrides: dict[str, Any] = {}
    for name, value in perturbations.items():
        perturbation = PERTURBATIONS[name]
        perturbation.check(value, spec)
        overrides.update(perturbation.overrides(spec, value))
    return overrides
