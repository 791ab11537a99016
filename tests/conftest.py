"""Shared fixtures: envs are expensive to build (about 1 s), so each task's env is built once."""

from __future__ import annotations

import os

# Headless rendering must be chosen before MuJoCo is first imported.
os.environ.setdefault("MUJOCO_GL", "egl")

import pytest

import sdrl_bench

NOMINAL_TASKS = ("grasp", "grasp_obstacle")
ALL_TASKS = ("grasp", "grasp_obstacle", "grasp_disturbed", "grasp_obstacle_disturbed")


@pytest.fixture(scope="session")
def env_cache():
    cache: dict[tuple[str, str], object] = {}

    def get(task: str, reward: str = "base"):
        key = (task, reward)
        if key not in cache:
            cache[key] = sdrl_bench.make(task, reward=reward)
        return cache[key]

    yield get
    for env in cache.values():
        env.close()
