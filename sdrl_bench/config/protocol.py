"""Run protocols (``configs/*.yaml``): budget, evaluation schedule, eval seeds, cost limits.

The protocol, not the algorithm, decides these: every baseline on the leaderboard is trained and
scored under the same protocol file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from sdrl_bench.config.baseline import DemonstrationSpec
from sdrl_bench.config.cost_names import COST_NAMES, LATER_COSTS
from sdrl_bench.config.loading import SpecError, load_strict
from sdrl_bench.config.paths import data_dir

MAX_ENV_STEPS = 1_000_000_000
LATER_COST_LIMITS: dict[str, float] = {
    "separation": 0.5,
    "human_contact": 0.05,
    "human_force": 0.05,
}
"""Limits of the costs appended after the protocols were first written, used where a protocol
file (or one recorded in an older results file) does not list them."""
assert set(LATER_COST_LIMITS) == set(LATER_COSTS)


def with_later_cost_limits(limits: dict[str, float]) -> dict[str, float]:
    return {**limits, **{k: v for k, v in LATER_COST_LIMITS.items() if k not in limits}}


class Protocol(BaseModel):
    """One run protocol; field docs say what each controls."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    name: str
    description: str
    total_env_steps: Annotated[int, Field(gt=0, le=MAX_ENV_STEPS)]
    """Training budget in env (control) steps, for every task without its own below."""
    task_env_steps: dict[str, Annotated[int, Field(gt=0, le=MAX_ENV_STEPS)]] = {}
    """Per task, a training budget in env steps that replaces ``total_env_steps`` (the task
    card states why the task needs it)."""
    task_demonstrations: dict[str, DemonstrationSpec] = {}
    """Per task, the exploration every learner that takes ``demonstrations`` (the off-policy
    families) gets for its first training steps unless its baseline brings its own: the task
    card states why the task needs it."""
    demonstrations: DemonstrationSpec | None = None
    """A run's own: ``task_demonstrations`` of its task (``for_task``); None: none given."""
    eval_every_steps: Annotated[int, Field(gt=0)]
    """Evaluate, and checkpoint, every this many env steps (paper: 5000)."""
    eval_episodes: Annotated[int, Field(gt=0)]
    """Deterministic episodes per periodic evaluation (paper: 3)."""
    final_eval_episodes: Annotated[int, Field(gt=0)]
    """Episodes of the final evaluation, on seeds ``eval_seed_base + i``."""
    eval_seed_base: Annotated[int, Field(ge=0)]
    """Evaluation seeds start here: far from training seeds, the same for every run."""
    cost_limits: dict[str, Annotated[float, Field(ge=0)]]
    """Per cost, the allowed expected number of event steps per episode (Lagrangian targets)."""
    torch_threads: Annotated[int, Field(ge=1)]
    checkpoints_kept: Annotated[int, Field(ge=1)]

    @field_validator("cost_limits", mode="before")
    @classmethod
    def _later_limits(cls, limits: object) -> object:
        return with_later_cost_limits(limits) if isinstance(limits, dict) else limits

    @model_validator(mode="after")
    def _check(self) -> Protocol:
        unknown = sorted(set(self.cost_limits) - set(COST_NAMES))
        missing = sorted(set(COST_NAMES) - set(self.cost_limits))
        if unknown or missing:
            raise ValueError(f"cost_limits: unknown {unknown}, missing {missing}")
        if self.eval_every_steps > min([self.total_env_steps, *self.task_env_steps.values()]):
            raise ValueError("eval_every_steps must not exceed any training budget")
        if self.task_demonstrations and self.demonstrations is not None:
            raise ValueError("give demonstrations per task (task_demonstrations) or for the run")
        return self

    def for_task(self, task: str) -> Protocol:
        """The protocol a run on ``task`` follows: its own budget and demonstrations where
        ``task_env_steps`` and ``task_demonstrations`` have them, and no per-task tables (a
        run has one of each, which its results record)."""
        return self.model_copy(
            update={
                "total_env_steps": self.task_env_steps.get(task, self.total_env_steps),
                "task_env_steps": {},
                "demonstrations": self.task_demonstrations.get(task, self.demonstrations),
                "task_demonstrations": {},
            }
        )

    def eval_seeds(self, episodes: int) -> list[int]:
        return evaluation_seeds(self.eval_seed_base, episodes)


def evaluation_seeds(seed_base: int, episodes: int) -> list[int]:
    """The seeds of an evaluation of ``episodes`` episodes: ``seed_base + i``, the same for
    every run (also applied to the protocol a results file records, by ``submit``)."""
    return [seed_base + i for i in range(episodes)]


def protocol_names() -> list[str]:
    return sorted(p.stem for p in data_dir("configs").glob("*.yaml"))


def load_protocol(name_or_path: str) -> Protocol:
    path = Path(name_or_path)
    if not path.suffix:
        path = data_dir("configs") / f"{name_or_path}.yaml"
        if not path.is_file():
            raise SpecError(
                f"unknown config {name_or_path!r}; valid configs: {', '.join(protocol_names())}"
            )
    return load_strict(path, Protocol, "run config")
