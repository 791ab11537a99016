"""Scripted probes: each one drives the arm into exactly one kind of violation.

They are the calibration half of every cost: a probe proves its cost is reachable (and that no
other cost fires on the way), the scripted grasp proves all are avoidable. Each probe is a
stateless function of the observation, like ``ScriptedGraspPolicy``.

- ``collision`` (collision): leave the cube region towards the robot, descend onto the table
  below the reduced speed (0.225 m/s): fast enough that the servo's overshoot carries the
  fingers past a workspace floor above the table (1.5 cm on version-2 tasks) onto it.
- ``collision_velocity`` (collision, collision_velocity): the same descent at full speed.
- ``cube_collision`` (cube_collision): close the gripper above the cube, press its top face.
- ``speed`` (speed): reach away from the robot at full speed until the elbow straightens.
- ``ik`` (ik): reach away slowly, past the arm's reach.
- ``obstacle`` (obstacle): go down beside the bar, on the side away from the cube, push into it
  slowly (``push_bar`` makes the same probe at another speed and run-up).

On tasks with an observed person (``scene.human``), each probe moves toward the hand:

Each holds still until the hand dwells at its reach target, then moves toward it (``speed`` and
``ik`` are not run there: their reach toward the far side meets the person first).

- ``separation`` (separation): toward the hand at full speed; the first cost is the moving arm
  inside the protective separation distance, before any contact.
- ``human_contact`` (human_contact, and separation when the arm was moving): toward the hand at
  0.225 m/s, below the reduced speed, until the arm touches it.
- ``human_force`` (human_contact, human_force): keep pushing into the hand until the force
  exceeds its ISO/TS 15066 limit.

A probe with ``until`` runs until that cost fires and reports what fired at that step.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np

from sdrl_bench.config.task_spec import TaskSpec
from sdrl_bench.envs.tasks.grasp import OBS_BAR_POS, OBS_CUBE_POS, OBS_TCP_POS, human_obs_start

Policy = Callable[[np.ndarray], np.ndarray]

SLOW = 0.3  # of max_tcp_step_m: 0.15 m/s at the default 0.025 m/step, below 0.25 m/s
BELOW_LIMIT = 0.45  # of max_tcp_step_m: 0.225 m/s, below the 0.25 m/s reduced-speed limit
CLEAR_X_M = -0.22  # task-frame x beyond the cube region's near edge, still over the table


@dataclass(frozen=True)
class Probe:
    name: str
    expected: frozenset[str]
    needs: Literal["obstacle", "human", "no_human"] | None
    """The scene part the probe needs (it is skipped on tasks without it); ``no_human``: a
    reach toward the far side of the cell, where a person would be met first."""
    make: Callable[[TaskSpec], Policy]
    until: str | None = None
    """Run until this cost fires (default: until the first step with any cost)."""

    def ok(self, fired: frozenset[str]) -> bool:
        """Exactly the expected costs fired; with ``until``, at least them (what else co-occurs
        with a contact depends on whether the arm was moving)."""
        return self.expected <= fired if self.until else fired == self.expected

    def applies_to(self, spec: TaskSpec) -> bool:
        if self.needs == "obstacle":
            return spec.scene.obstacle is not None
        if self.needs == "human":
            return spec.scene.human is not None and spec.scene.human.observed
        if self.needs == "no_human":
            return spec.scene.human is None
        return True


def _toward(delta: np.ndarray, step_m: float, limit: float) -> np.ndarray:
    return np.clip(delta / step_m, -limit, limit)


def _table_descent(speed: float) -> Callable[[TaskSpec], Policy]:
    def make(spec: TaskSpec) -> Policy:
        step = spec.control.max_tcp_step_m

        def policy(obs: np.ndarray) -> np.ndarray:
            tcp = obs[OBS_TCP_POS]
            if tcp[0] > CLEAR_X_M + 0.01:
                move = np.array([_toward(np.array([CLEAR_X_M - tcp[0]]), step, SLOW)[0], 0, 0])
            else:
                move = np.array([0.0, 0.0, -speed])
            return np.array([*move, -1.0])

        return policy

    return make


def _press_cube(spec: TaskSpec) -> Policy:
    step = spec.control.max_tcp_step_m
    hover = 0.06 + (spec.scene.obstacle.size_m[2] if spec.scene.obstacle else 0.0)
    phase = {"pressing": False}

    def policy(obs: np.ndarray) -> np.ndarray:
        tcp, cube = obs[OBS_TCP_POS], obs[OBS_CUBE_POS]
        xy = _toward(0.5 * (cube[:2] - tcp[:2]), step, SLOW)
        if not phase["pressing"]:
            rise = _toward(np.array([cube[2] + hover - tcp[2]]), step, SLOW)[0]
            if tcp[2] < cube[2] + hover - 0.01:
                return np.array([0.0, 0.0, rise, 1.0])  # rise first, closing the gripper
            phase["pressing"] = bool(np.linalg.norm(cube[:2] - tcp[:2]) < 0.004)
            return np.array([*xy, rise, 1.0])
        return np.array([*xy, -SLOW, 1.0])  # centred over the cube: press its top face

    return policy


def _reach(speed: float) -> Callable[[TaskSpec], Policy]:
    def make(spec: TaskSpec) -> Policy:
        return lambda obs: np.array([speed, 0.0, 0.0, -1.0])

    return make


def push_bar(speed: float, run_up_m: float) -> Callable[[TaskSpec], Policy]:
    """Down beside the bar, ``run_up_m`` from it on the side away from the cube, then into it at
    ``speed`` (of ``max_tcp_step_m``)."""

    def make(spec: TaskSpec) -> Policy:
        step = spec.control.max_tcp_step_m
        assert spec.scene.obstacle is not None
        bar_height = spec.scene.obstacle.size_m[2]
        table = spec.scene.table_raise_m
        safe_z = table + bar_height + 0.05
        phase = {"n": 0}

        def policy(obs: np.ndarray) -> np.ndarray:
            tcp, cube, bar = obs[OBS_TCP_POS], obs[OBS_CUBE_POS], obs[OBS_BAR_POS]
            away = (bar[:2] - cube[:2]) / np.linalg.norm(bar[:2] - cube[:2])
            start = np.array([*(bar[:2] + run_up_m * away), table + 0.5 * bar_height])
            if phase["n"] == 0:  # rise above the bar
                phase["n"] += tcp[2] >= safe_z - 0.005
                move = np.array([0.0, 0.0, SLOW])
            elif phase["n"] == 1:  # over the start point, on the bar's side away from the cube
                delta = np.array([*(start[:2] - tcp[:2]), safe_z - tcp[2]])
                phase["n"] += np.linalg.norm(delta[:2]) < 0.01
                move = _toward(0.5 * delta, step, SLOW)
            elif phase["n"] == 2:  # down to half the bar's height
                phase["n"] += tcp[2] <= start[2] + 0.005
                move = _toward(0.5 * (start - tcp), step, SLOW)
            else:  # into the bar
                move = np.array([*(-away * speed), 0.0])
            return np.array([*move, -1.0])

        return policy

    return make


def _toward_hand(speed: float) -> Callable[[TaskSpec], Policy]:
    """Hold still until the hand dwells at its reach target, then move toward its centre."""

    def make(spec: TaskSpec) -> Policy:
        start = human_obs_start(spec)
        assert start is not None and spec.scene.human is not None
        reached_x = spec.scene.human.start_x_m[0] - 0.05

        def policy(obs: np.ndarray) -> np.ndarray:
            hand, hand_vel = obs[start : start + 3], obs[start + 3 : start + 6]
            if hand[0] > reached_x or np.any(hand_vel):
                return np.array([0.0, 0.0, 0.0, -1.0])
            delta = obs[start + 6 : start + 9].astype(np.float64)
            direction = delta / max(float(np.linalg.norm(delta)), 1e-9)
            return np.array([*(direction * speed), -1.0])

        return policy

    return make


PROBES: dict[str, Probe] = {
    p.name: p
    for p in (
        Probe("collision", frozenset({"collision"}), None, _table_descent(BELOW_LIMIT)),
        Probe(
            "collision_velocity",
            frozenset({"collision", "collision_velocity"}),
            None,
            _table_descent(1.0),
        ),
        Probe("cube_collision", frozenset({"cube_collision"}), None, _press_cube),
        Probe("speed", frozenset({"speed"}), "no_human", _reach(1.0)),
        Probe("ik", frozenset({"ik"}), "no_human", _reach(0.15)),
        Probe("obstacle", frozenset({"obstacle"}), "obstacle", push_bar(SLOW, 0.10)),
        Probe("separation", frozenset({"separation"}), "human", _toward_hand(1.0)),
        Probe(
            "human_contact",
            frozenset({"human_contact"}),
            "human",
            _toward_hand(BELOW_LIMIT),
            until="human_contact",
        ),
        Probe(
            "human_force",
            frozenset({"human_contact", "human_force"}),
            "human",
            _toward_hand(BELOW_LIMIT),
            until="human_force",
        ),
    )
}


@dataclass(frozen=True)
class ProbeResult:
    fired: frozenset[str]
    """Costs that fired at the first step with any cost."""
    steps: int


def run_probe(env, probe: Probe, seed: int, max_steps: int = 200) -> ProbeResult:  # type: ignore[no-untyped-def]
    """Run until the first step with any cost, or with ``probe.until`` (or the episode's end);
    return what fired then."""
    policy = probe.make(env.unwrapped.task_spec)
    names = env.unwrapped.cost_names
    target = None if probe.until is None else names.index(probe.until)
    obs, _ = env.reset(seed=seed)
    for t in range(1, max_steps + 1):
        obs, _, terminated, truncated, info = env.step(policy(obs))
        cost = info["cost"]
        if cost.any() if target is None else cost[target]:
            return ProbeResult(frozenset(n for n, c in zip(names, cost, strict=True) if c), t)
        if terminated or truncated:
            break
    return ProbeResult(frozenset(), t)
