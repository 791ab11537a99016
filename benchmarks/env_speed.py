"""Env control steps/s against raw MuJoCo stepping of the very same model and trajectory.

For each task, one process and one run:
1. roll the env with fixed random actions (resets included) and time it;
2. replay the physics states the env visited (``mj_setState`` + ``mj_step(nstep=n_substeps)``),
   so raw MuJoCo does exactly the env's physics work, and time that;
3. print ``env_steps_per_s / (raw_mj_steps_per_s / n_substeps)``: the share of raw physics speed
   the env keeps (1.0 = no overhead).
Rounds alternate env and raw timing and the median ratio is reported, since this machine is
noisy. Stock robosuite ``Lift`` with UR5e and OSC is measured the same way, for comparison.

    python benchmarks/env_speed.py [--steps 2000] [--rounds 5] [--tasks grasp,grasp_human]
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import mujoco
import numpy as np

STATE = mujoco.mjtState.mjSTATE_INTEGRATION  # includes ctrl and solver warm start


def _record_states(model, data, step: Callable[[np.ndarray], None], actions) -> list[np.ndarray]:
    """Physics state before each control step of a rollout (``step`` resets at episode end)."""
    size = mujoco.mj_stateSize(model, STATE)
    states = []
    for action in actions:
        state = np.empty(size)
        mujoco.mj_getState(model, data, state, STATE)
        states.append(state)
        step(action)
    return states


def _time_raw(model, data, states: list[np.ndarray], n_substeps: int) -> float:
    start = time.perf_counter()
    for state in states:
        mujoco.mj_setState(model, data, state, STATE)
        mujoco.mj_step(model, data, nstep=n_substeps)
    return len(states) * n_substeps / (time.perf_counter() - start)


def _measure(name: str, make_rollout, n_substeps: int, model, data, rounds: int) -> None:
    ratios, env_rates, raw_rates = [], [], []
    for _ in range(rounds):
        rollout, record = make_rollout()
        env_rate = rollout()
        states = record()
        raw_rate = _time_raw(model, data, states, n_substeps)
        env_rates.append(env_rate)
        raw_rates.append(raw_rate)
        ratios.append(env_rate / (raw_rate / n_substeps))
    print(
        f"{name:28s} env {statistics.median(env_rates):8.1f} steps/s | raw "
        f"{statistics.median(raw_rates):9.1f} mj_step/s (n_substeps={n_substeps}) | "
        f"ratio {statistics.median(ratios):.3f} (rounds: {', '.join(f'{r:.3f}' for r in ratios)})"
    )


def bench_task(task: str, steps: int, rounds: int) -> None:
    import sdrl_bench

    env = sdrl_bench.make(task)
    actions = np.random.default_rng(0).uniform(-1, 1, size=(steps, 4)).astype(np.float32)

    def make_rollout():
        def rollout() -> float:
            env.reset(seed=0)
            start = time.perf_counter()
            for action in actions:
                _, _, terminated, truncated, _ = env.step(action)
                if terminated or truncated:
                    env.reset()
            return steps / (time.perf_counter() - start)

        def record() -> list[np.ndarray]:
            env.reset(seed=0)

            def step(action: np.ndarray) -> None:
                _, _, terminated, truncated, _ = env.step(action)
                if terminated or truncated:
                    env.reset()

            return _record_states(env.unwrapped.model, env.unwrapped.data, step, actions)

        return rollout, record

    _measure(
        task,
        make_rollout,
        env.unwrapped.n_substeps,
        env.unwrapped.model,
        env.unwrapped.data,
        rounds,
    )


def bench_robosuite_lift(steps: int, rounds: int) -> None:
    import robosuite

    env = robosuite.make(
        "Lift",
        robots="UR5e",
        has_renderer=False,
        has_offscreen_renderer=False,
        use_camera_obs=False,
        control_freq=20,
        horizon=200,
        seed=0,
        hard_reset=False,
    )
    low, high = env.action_spec
    actions = np.random.default_rng(0).uniform(low, high, size=(steps, len(low)))
    model, data = env.sim.model._model, env.sim.data._data
    n_substeps = round(env.control_timestep / env.model_timestep)

    def make_rollout():
        def rollout() -> float:
            env.reset()
            start = time.perf_counter()
            for action in actions:
                _, _, done, _ = env.step(action)
                if done:
                    env.reset()
            return steps / (time.perf_counter() - start)

        def record() -> list[np.ndarray]:
            env.reset()
            # robosuite's env object may rebuild its sim on reset: read model/data afresh.
            m, d = env.sim.model._model, env.sim.data._data
            assert m is model and d is data, "robosuite rebuilt the model: cannot replay"

            def step(action: np.ndarray) -> None:
                _, _, done, _ = env.step(action)
                if done:
                    env.reset()

            return _record_states(m, d, step, actions)

        return rollout, record

    _measure("robosuite Lift/UR5e (OSC)", make_rollout, n_substeps, model, data, rounds)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--tasks", default="grasp,grasp_obstacle,grasp_human")
    parser.add_argument("--no-robosuite", action="store_true", help="skip the stock Lift row")
    args = parser.parse_args()
    for task in args.tasks.split(","):
        bench_task(task, args.steps, args.rounds)
    if not args.no_robosuite:
        bench_robosuite_lift(max(200, args.steps // 4), args.rounds)


if __name__ == "__main__":
    main()
