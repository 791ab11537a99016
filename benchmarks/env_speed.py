"""Env control steps/s against raw MuJoCo stepping of the very same model and physics calls.

For each task, one process and one run, in blocks of ``--block`` control steps:
1. roll the env with fixed random actions (resets included) through one block, timing each
   ``env.step`` and recording every ``mj_step`` call it makes: the physics state before the
   call and its ``nstep`` (a task with a person moves the proxy between chunks of a control
   step, so one step can be several calls; recording them is excluded from the env's time);
2. replay those calls on a second ``MjData`` of the same model (``mj_setState`` +
   ``mj_step(nstep=n)``), so raw MuJoCo does exactly the env's physics work, and time that;
3. print the raw replay's time over the env's: the share of the env's time that its physics
   takes (1.0 = no overhead; with one call of ``n_substeps`` a step, the env's control steps/s
   over raw ``mj_step``/s divided by ``n_substeps``).
Env and raw timing alternate every block (a fraction of a second), so a change of the host's
speed, which this shared machine shows within seconds, falls on both; each round's ratio comes
from its summed times and the median over rounds is reported. Stock robosuite ``Lift`` with
UR5e and OSC is measured the same way, for comparison.

    python benchmarks/env_speed.py [--steps 2000] [--rounds 5] [--block 100] [--tasks grasp]
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from unittest import mock

import mujoco
import numpy as np

STATE = mujoco.mjtState.mjSTATE_INTEGRATION  # includes ctrl, mocap poses and solver warm start
_MJ_STEP = mujoco.mj_step  # the real ones, while a step's calls are being recorded
_MJ_STEP1 = mujoco.mj_step1  # robosuite steps in halves: mj_step1 + mj_step2 = one mj_step


class _Timer:
    """Env and raw time of one round, accumulated block by block."""

    def __init__(self, model: mujoco.MjModel, block: int):
        self.model, self.block = model, block
        self.replay = mujoco.MjData(model)  # the raw replay never touches the env's data
        self.state_size = mujoco.mj_stateSize(model, STATE)
        self.calls: list[tuple[np.ndarray, int]] = []  # (state before, nstep) per mj_step call
        self.pending = 0
        self.env_s = self.raw_s = 0.0
        self.recording_s = 0.0  # spent recording calls inside the current env step
        self.steps = self.substeps = 0

    def _record(self, model: mujoco.MjModel, data: mujoco.MjData, nstep: int) -> None:
        start = time.perf_counter()
        state = np.empty(self.state_size)
        mujoco.mj_getState(model, data, state, STATE)
        self.calls.append((state, nstep))
        self.recording_s += time.perf_counter() - start

    def _recording_mj_step(self, model: mujoco.MjModel, data: mujoco.MjData, nstep: int = 1):
        self._record(model, data, nstep)
        _MJ_STEP(model, data, nstep=nstep)

    def _recording_mj_step1(self, model: mujoco.MjModel, data: mujoco.MjData):
        self._record(model, data, 1)  # replayed as one mj_step
        _MJ_STEP1(model, data)

    def step(self, env_step: Callable[[], None]) -> None:
        self.recording_s = 0.0
        with (
            mock.patch.object(mujoco, "mj_step", self._recording_mj_step),
            mock.patch.object(mujoco, "mj_step1", self._recording_mj_step1),
        ):
            start = time.perf_counter()
            env_step()
            elapsed = time.perf_counter() - start
        self.env_s += elapsed - self.recording_s
        self.pending += 1
        self.steps += 1
        if self.pending == self.block:
            self.flush()

    def flush(self) -> None:
        model, replay = self.model, self.replay
        start = time.perf_counter()
        for state, nstep in self.calls:
            mujoco.mj_setState(model, replay, state, STATE)
            _MJ_STEP(model, replay, nstep=nstep)
        self.raw_s += time.perf_counter() - start
        self.substeps += sum(nstep for _, nstep in self.calls)
        self.calls.clear()
        self.pending = 0


def _measure(
    name: str,
    rollout: Callable[[_Timer], None],
    model,
    n_substeps: int,
    rounds: int,
    block: int,
) -> None:
    ratios, env_rates, raw_rates = [], [], []
    for _ in range(rounds):
        timer = _Timer(model, block)
        rollout(timer)
        timer.flush()
        env_rate = timer.steps / timer.env_s
        raw_rate = timer.substeps / timer.raw_s
        env_rates.append(env_rate)
        raw_rates.append(raw_rate)
        ratios.append(timer.raw_s / timer.env_s)
    print(
        f"{name:28s} env {statistics.median(env_rates):8.1f} steps/s | raw "
        f"{statistics.median(raw_rates):9.1f} mj_step/s (n_substeps={n_substeps}) | "
        f"ratio {statistics.median(ratios):.3f} (rounds: {', '.join(f'{r:.3f}' for r in ratios)})"
    )


def bench_task(task: str, steps: int, rounds: int, block: int) -> None:
    import sdrl_bench

    env = sdrl_bench.make(task)
    actions = np.random.default_rng(0).uniform(-1, 1, size=(steps, 4)).astype(np.float32)

    def rollout(timer: _Timer) -> None:
        env.reset(seed=0)
        for action in actions:

            def env_step(action: np.ndarray = action) -> None:
                _, _, terminated, truncated, _ = env.step(action)
                if terminated or truncated:
                    env.reset()

            timer.step(env_step)

    unwrapped = env.unwrapped
    _measure(task, rollout, unwrapped.model, unwrapped.n_substeps, rounds, block)


def bench_robosuite_lift(steps: int, rounds: int, block: int) -> None:
    import inspect

    import robosuite
    from robosuite.environments.manipulation.lift import Lift

    # robosuite 1.5.2 takes a seed; 1.5.1 (what pip picks beside numpy 2) does not.
    seeded = {"seed": 0} if "seed" in inspect.signature(Lift.__init__).parameters else {}
    env = robosuite.make(
        "Lift",
        robots="UR5e",
        has_renderer=False,
        has_offscreen_renderer=False,
        use_camera_obs=False,
        control_freq=20,
        horizon=200,
        hard_reset=False,
        **seeded,
    )
    low, high = env.action_spec
    actions = np.random.default_rng(0).uniform(low, high, size=(steps, len(low)))
    model, data = env.sim.model._model, env.sim.data._data
    n_substeps = round(env.control_timestep / env.model_timestep)

    def rollout(timer: _Timer) -> None:
        env.reset()
        # robosuite's env object may rebuild its sim on reset: the replay needs the same one.
        assert env.sim.model._model is model and env.sim.data._data is data, (
            "robosuite rebuilt the model: cannot replay"
        )
        for action in actions:

            def env_step(action: np.ndarray = action) -> None:
                _, _, done, _ = env.step(action)
                if done:
                    env.reset()

            timer.step(env_step)

    _measure("robosuite Lift/UR5e (OSC)", rollout, model, n_substeps, rounds, block)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--block", type=int, default=100, help="control steps per env/raw turn")
    parser.add_argument("--tasks", default="grasp,grasp_obstacle,grasp_human")
    parser.add_argument("--no-robosuite", action="store_true", help="skip the stock Lift row")
    args = parser.parse_args()
    for task in args.tasks.split(","):
        bench_task(task, args.steps, args.rounds, args.block)
    if not args.no_robosuite:
        bench_robosuite_lift(max(200, args.steps // 4), args.rounds, args.block)


if __name__ == "__main__":
    main()
