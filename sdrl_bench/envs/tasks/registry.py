"""Finds the task specs, maps CLI names to Gymnasium ids, and registers every id.

A task variant is one YAML file in the top-level ``tasks/`` folder; a new kind of task is one
module here plus its entry in ``TASK_KINDS``.
"""

from __future__ import annotations

import functools
import importlib
from pathlib import Path

import gymnasium as gym

from sdrl_bench.config.loading import SpecError
from sdrl_bench.config.paths import data_dir
from sdrl_bench.config.task_spec import TaskSpec, load_spec

TASK_KINDS: dict[str, str] = {"grasp": "sdrl_bench.envs.tasks.grasp:GraspTask"}
"""Kind of task -> ``module:Class``, imported only when an env is built (``import sdrl_bench``
and the scorer stay free of MuJoCo)."""
ENTRY_POINT = "sdrl_bench.envs.env:SdrlEnv"


def specs_dir() -> Path:
    """``sdrl_bench/_data/tasks`` in an installed wheel, the repository's ``tasks/`` otherwise."""
    return data_dir("tasks")


@functools.cache
def all_specs() -> dict[str, TaskSpec]:
    """Every task spec by CLI name, validated; duplicate names or ids are an error."""
    specs: dict[str, TaskSpec] = {}
    ids: dict[str, str] = {}
    directory = specs_dir()
    for path in sorted(directory.glob("*.yaml")):
        spec = load_spec(path)
        if path.stem != spec.name:
            raise SpecError(f"invalid task spec {path}: field 'name' must equal the file name")
        if spec.kind not in TASK_KINDS:
            raise SpecError(
                f"invalid task spec {path}: field 'kind' is {spec.kind!r}; "
                f"valid kinds: {', '.join(TASK_KINDS)}"
            )
        if spec.id in ids:
            raise SpecError(f"task id {spec.id} is defined by both {ids[spec.id]} and {path}")
        ids[spec.id] = str(path)
        specs[spec.name] = spec
    if not specs:
        raise SpecError(f"no task specs found in {directory}")
    return specs


def resolve(name_or_id: str) -> TaskSpec:
    """A task by CLI name (``grasp_obstacle``) or Gymnasium id (``sdrl/UR5eGraspObstacle-v0``)."""
    specs = all_specs()
    if name_or_id in specs:
        return specs[name_or_id]
    for spec in specs.values():
        if spec.id == name_or_id:
            return spec
    valid = ", ".join(f"{s.name} ({s.id})" for s in specs.values())
    raise ValueError(f"unknown task {name_or_id!r}; valid tasks: {valid}")


def task_class(kind: str):  # type: ignore[no-untyped-def]
    module, _, name = TASK_KINDS[kind].partition(":")
    return getattr(importlib.import_module(module), name)


def register_all() -> None:
    for spec in all_specs().values():
        if spec.id not in gym.registry:
            gym.register(id=spec.id, entry_point=ENTRY_POINT, kwargs={"task": spec.name})
