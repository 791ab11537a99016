"""Same seed, same trajectory, bit for bit: in one process, across envs, across processes."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from collections import deque

import numpy as np
import pytest

import sdrl_bench
from tests.conftest import ALL_TASKS, NOMINAL_TASKS
from tests.trajectory import fingerprint, rollout, steps_from_here

STEPS = 150


@pytest.mark.parametrize("task", NOMINAL_TASKS)
def test_same_seed_same_trajectory_in_one_env(env_cache, task):
    env = env_cache(task)
    first = fingerprint(rollout(env, seed=7, steps=STEPS))
    rollout(env, seed=99, steps=40)  # an unrelated episode in between must leave no trace
    assert fingerprint(rollout(env, seed=7, steps=STEPS)) == first


@pytest.mark.parametrize("task", NOMINAL_TASKS)
def test_same_seed_same_trajectory_in_a_fresh_env(env_cache, task):
    fresh = sdrl_bench.make(task)
    assert fingerprint(rollout(fresh, seed=3, steps=STEPS)) == fingerprint(
        rollout(env_cache(task), seed=3, steps=STEPS)
    )


def test_same_seed_same_trajectory_across_processes(env_cache):
    code = textwrap.dedent(
        f"""
        import sdrl_bench
        from tests.trajectory import fingerprint, rollout, steps_from_here
        for task in {NOMINAL_TASKS!r}:
            print(fingerprint(rollout(sdrl_bench.make(task), seed=11, steps={STEPS})))
        """
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        cwd=str(__import__("pathlib").Path(__file__).resolve().parents[2]),
    )
    here = [fingerprint(rollout(env_cache(t), seed=11, steps=STEPS)) for t in NOMINAL_TASKS]
    assert out.stdout.split() == here


@pytest.mark.parametrize("task", NOMINAL_TASKS)
def test_different_seeds_give_different_initial_states(env_cache, task):
    env = env_cache(task)
    starts = [env.reset(seed=s)[0] for s in range(5)]
    for i in range(len(starts)):
        for j in range(i + 1, len(starts)):
            assert not np.array_equal(starts[i], starts[j])


def test_every_task_randomises_cube_tcp_and_bar(env_cache):
    from sdrl_bench.envs.tasks.grasp import OBS_BAR_POS, OBS_CUBE_POS, OBS_TCP_POS

    env = env_cache("grasp_obstacle")
    obs = np.stack([env.reset(seed=s)[0] for s in range(20)])
    for part in (OBS_CUBE_POS, OBS_TCP_POS, OBS_BAR_POS):
        assert obs[:, part][:, :2].std(axis=0).min() > 0.005


def test_observation_does_not_alias_simulator_memory(env_cache):
    env = env_cache("grasp")
    obs, _ = env.reset(seed=0)
    kept = obs.copy()
    env.step(np.array([1.0, 0.0, 0.0, 1.0]))
    assert np.array_equal(obs, kept)


def test_reset_without_seed_continues_the_episode_stream(env_cache):
    env = env_cache("grasp")
    env.reset(seed=5)
    a = env.reset()[0]
    env.reset(seed=5)
    assert np.array_equal(env.reset()[0], a)


def _continue(env, actions) -> str:
    return fingerprint(steps_from_here(env, actions))


def _plain(value):
    """``value`` with arrays as (dtype, shape, bytes) and dataclasses as dicts, for ``==``."""
    import dataclasses

    if isinstance(value, np.ndarray):
        return (str(value.dtype), value.shape, value.tobytes())
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return _plain({f.name: getattr(value, f.name) for f in dataclasses.fields(value)})
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple | deque):
        return [_plain(v) for v in value]
    return value


@pytest.mark.parametrize(
    ("task", "overrides"),
    [
        *((task, None) for task in (*ALL_TASKS, "grasp_human", "grasp_human_disturbed")),
        ("grasp", {"control.action_latency_steps": 2}),  # commands in flight
    ],
)
def test_a_restored_state_continues_the_episode_bit_for_bit(env_cache, task, overrides):
    """What a checkpoint keeps of a training env mid-episode (``get_state``, through pickle as
    on disk) continues it in a fresh env, and in one that ran other episodes, exactly as the
    uninterrupted env goes on, across episode ends (the next episodes' draws included)."""
    import pickle

    rng = np.random.default_rng(5)
    head, tail = rng.uniform(-1, 1, size=(37, 4)), rng.uniform(-1, 1, size=(260, 4))
    original = sdrl_bench.make(task, overrides=overrides)
    original.reset(seed=21)
    _continue(original, head)
    saved = pickle.dumps(original.unwrapped.get_state())
    expected = _continue(original, tail)
    fresh = sdrl_bench.make(task, overrides=overrides)
    fresh.unwrapped.set_state(pickle.loads(saved))
    assert _plain(fresh.unwrapped.get_state()) == _plain(pickle.loads(saved))  # every field
    assert _continue(fresh, tail) == expected
    used = sdrl_bench.make(task, overrides=overrides) if overrides else env_cache(task)
    rollout(used, seed=4, steps=60)  # another episode: its bar placement, contacts, counters
    used.unwrapped.set_state(pickle.loads(saved))
    assert _continue(used, tail) == expected
    with pytest.raises(ValueError, match="cannot continue"):
        sdrl_bench.make("grasp" if task != "grasp" else "grasp_obstacle").unwrapped.set_state(
            pickle.loads(saved)
        )
