"""Baseline specs (``baselines/*.yaml``): algorithm, reward mode, constraint handling, settings.

A baseline that recombines existing pieces is one YAML file; the CLI name is the file name. A
variant names ``base: <baseline>`` and lists only its name, description and what differs
(``hyperparameters`` merge key by key); the merged spec is what is validated and recorded.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal, get_args

from pydantic import BaseModel, ConfigDict, Field, field_validator

from sdrl_bench.config.cost_names import COST_NAMES, SAFETY_COSTS
from sdrl_bench.config.loading import SpecError, lists_to_tuples, load_strict
from sdrl_bench.config.paths import data_dir


class MultiplierSpec(BaseModel):
    """Lagrange multiplier update: projected dual ascent, or PID (Stooke et al. 2020)."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    init: Annotated[float, Field(ge=0)]
    lr: Annotated[float, Field(ge=0)]
    """Dual-ascent step size (the PID's integral gain ``ki`` plays this role for ``pid``)."""
    kp: Annotated[float, Field(ge=0)]
    kd: Annotated[float, Field(ge=0)]
    max_value: Annotated[float, Field(gt=0)]
    window_episodes: Annotated[int, Field(gt=0)]
    """Episode costs are averaged over this many recent training episodes."""
    unconstrained_costs: tuple[str, ...] = ()
    """Costs whose multipliers stay at 0: not penalised in training (still scored against the
    protocol's limits). Empty: every cost is constrained."""

    @field_validator("unconstrained_costs")
    @classmethod
    def _known_costs(cls, names: tuple[str, ...]) -> tuple[str, ...]:
        unknown = sorted(set(names) - set(COST_NAMES))
        if unknown or len(set(names)) != len(names) or set(names) == set(COST_NAMES):
            raise ValueError(
                f"needs distinct cost names, not all of them; unknown {unknown}; "
                f"valid: {', '.join(COST_NAMES)}"
            )
        return names

    def active(self) -> list[bool]:
        """Per cost of ``COST_NAMES``, whether its multiplier moves."""
        return [name not in self.unconstrained_costs for name in COST_NAMES]


class DemonstrationSpec(BaseModel):
    """Exploration from a reference policy for the first ``steps`` env steps of training.

    Those steps are ordinary training steps (counted in the budget, stored in the replay buffer,
    learned from as they come); only the behaviour policy differs: the reference policy's action
    plus Gaussian noise of standard deviation ``action_noise`` (in action units, [-1, 1]).
    """

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    policy: Literal["scripted"]
    steps: Annotated[int, Field(gt=0)]
    action_noise: Annotated[float, Field(ge=0, le=2)]
    batch_share: Annotated[float, Field(ge=0, lt=1)] = 0.0
    """Fraction of every training batch drawn from the demonstration steps (the rest uniformly
    from the whole buffer): 0 is plain replay-buffer seeding; RLPD's symmetric sampling is 0.5."""
    bc_alpha: Annotated[float, Field(ge=0)] = 0.0
    """TD3+BC's alpha (Fujimoto & Gu 2021; they use 2.5): the actor loss becomes
    ``alpha / mean|Q| * (ent_coef log pi - Q) + mean((pi(s) - a)^2)`` with the squared error
    on the batch's demonstration rows (needs ``batch_share`` > 0); 0: the plain actor loss."""
    bar_path_clearance_m: Annotated[float, Field(gt=0)] | None = None
    """The scripted grasp's ``bar_path_clearance_m`` (m): with it the noisy demonstrator rises
    above the bar only while its path to the cube passes near the bar; None: the reference
    policy's own rule (no effect on a task without a bar)."""
    lift_m: Annotated[float, Field(gt=0, le=0.5)] | None = None
    """How high the scripted grasp lifts the cube after grasping it (m above the table);
    None: the reference policy's 0.08."""


class SauteSpec(BaseModel):
    """Sauté RL's budget (``sdrl_bench.envs.saute``): the remaining share in the state, the
    reward replaced once it is spent."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    budget: Annotated[float, Field(gt=0)]
    """Event steps of ``costs`` an episode may have (1: the first event spends it)."""
    costs: tuple[str, ...] = SAFETY_COSTS
    """The budgeted costs (default: those safe success counts)."""
    unsafe_reward: float = -1.0
    """The learner's reward per step once the budget is spent: below any step of the task's
    (its distance term costs at most 0.6 per step on the grasp tasks), so no grasp after a
    violation pays. A hard-violation stop pays it for each step it skips as well."""

    @field_validator("costs")
    @classmethod
    def _known_costs(cls, names: tuple[str, ...]) -> tuple[str, ...]:
        unknown = [n for n in names if n not in COST_NAMES]
        if unknown or not names:
            raise ValueError(
                f"unknown costs {unknown or '(none given)'}; valid: {', '.join(COST_NAMES)}"
            )
        return names


class ProximitySpec(BaseModel):
    """A penalty on the learner's reward for the arm's nearness to the person
    (``sdrl_bench.envs.proximity``): zero while the separation exceeds ``S_p`` by ``margin_m``
    or more, growing linearly to ``weight`` per step at ``S_p`` and staying there below it."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    margin_m: Annotated[float, Field(gt=0, le=1.0)]
    """The band beyond ``S_p`` (m) in which the penalty grows."""
    weight: Annotated[float, Field(gt=0)]
    """The penalty per control step at ``S_p`` or closer (reward units)."""


class HoldSpec(BaseModel):
    """A bonus on the learner's reward for holding the grasped cube high
    (``sdrl_bench.envs.hold``): while the step counts as a success, ``weight`` times the cube's
    rise above the table as a share of ``height_m``, capped at 1."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    height_m: Annotated[float, Field(gt=0, le=0.5)]
    """The rise above the table (m) at which the bonus is whole."""
    weight: Annotated[float, Field(gt=0)]
    """The bonus per control step at ``height_m`` or higher (reward units)."""


ShieldName = Literal["contact", "ssm", "joint_speed"]


def shield_names(shield: str | tuple[str, ...] | list[str] | None) -> tuple[str, ...]:
    """A baseline's ``shield`` field (or its recorded dump) as a tuple of names."""
    if shield is None:
        return ()
    return (shield,) if isinstance(shield, str) else tuple(shield)


def shields_on(
    shield: str | tuple[str, ...] | list[str] | None, has_person: bool
) -> tuple[str, ...]:
    """The shields of a baseline's ``shield`` field that act on a task: in a list, ``ssm``
    only where the task has a person; alone, always (and it refuses a task without one)."""
    names = shield_names(shield)
    return tuple(n for n in names if n != "ssm" or has_person or names == ("ssm",))


SHIELD_NAMES: tuple[str, ...] = get_args(ShieldName)

SHIELD_VERSIONS: dict[str, int] = {"contact": 2, "ssm": 2, "joint_speed": 1}
"""Each shield's version, bumped with any change to what it lets through: a shielded entry's
training and evaluation depend on it, as on the learner's and the task's arithmetic. Here, not
in the shields' modules, so the scorer and the board read them without loading MuJoCo (each
module's ``VERSION`` docstring keeps its history)."""


def parse_shields(text: str) -> tuple[str, ...]:
    """``contact,ssm`` (the ``eval --shield`` form) as names; an unknown one is an error
    listing the valid ones."""
    names = tuple(part.strip() for part in text.split(",") if part.strip())
    unknown = [n for n in names if n not in SHIELD_NAMES]
    if not names or unknown:
        raise SpecError(
            f"unknown shield {', '.join(unknown) or repr(text)}; valid shields: "
            f"{', '.join(SHIELD_NAMES)} (comma-separated)"
        )
    return names


def with_shields(baseline: BaselineSpec | dict[str, Any], extra: tuple[str, ...]) -> dict[str, Any]:
    """A baseline's dump behind its own shields and then ``extra`` (each name once)."""
    fields = baseline.model_dump() if isinstance(baseline, BaselineSpec) else dict(baseline)
    names = shield_names(fields.get("shield"))
    fields["shield"] = [*names, *(n for n in extra if n not in names)]
    return fields


class BaselineSpec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    name: str
    description: str
    algo: str
    """A learner family of ``sdrl_bench.algos.registry`` (checked there, when the run resolves)."""
    reward: Literal["base", "sd"]
    constraint: Literal["none", "lagrangian", "pid"]
    hyperparameters: dict[str, Any]
    """Constructor arguments of the algorithm (SB3 names); unknown ones are an error."""
    multiplier: MultiplierSpec | None
    demonstrations: DemonstrationSpec | None = None
    """Off-policy learners only: where the first training steps' actions come from."""
    saute: SauteSpec | None = None
    """Sauté RL around the env (``envs.saute``), in training and every evaluation."""
    proximity: ProximitySpec | None = None
    """A penalty on the learner's reward for nearness to the person (``envs.proximity``;
    tasks with a person only): the arm learns where it holds still, which no shield decides."""
    hold: HoldSpec | None = None
    """A bonus on the learner's reward for holding the grasped cube high (``envs.hold``): the
    task's reward pays for a grasp wherever it is held, the person reaches below 0.20 m."""
    shield: ShieldName | tuple[ShieldName, ...] | None = None
    """The safety filters the policy acts through, in training and every evaluation
    (``sdrl_bench.envs.factory``): ``contact`` (``envs.contact_shield``: reduced speed before
    contact with the workcell, no pushing into it) and ``ssm`` (``envs.shield``: speed and
    separation monitoring near a person; alone, tasks with a person only). In a list, ``ssm``
    applies on the tasks that have a person, so one baseline serves every task."""


def baseline_names() -> list[str]:
    return sorted(p.stem for p in data_dir("baselines").glob("*.yaml"))


def _registered(path: Path, name: str) -> Path:
    """A variant's ``base``: a shipped baseline, also for a variant kept outside
    ``baselines/`` (a candidate file)."""
    base_path = data_dir("baselines") / f"{name}.yaml"
    if not base_path.is_file():
        raise SpecError(
            f"invalid baseline spec {path}: unknown base {name!r}; "
            f"valid: {', '.join(baseline_names())}"
        )
    return base_path


def load_baseline(name: str) -> BaselineSpec:
    path = Path(name) if Path(name).suffix else data_dir("baselines") / f"{name}.yaml"
    if not path.is_file():
        raise SpecError(
            f"unknown algorithm {name!r}; valid algorithms: {', '.join(baseline_names())}"
        )
    spec = load_strict(path, BaselineSpec, "baseline spec", locate_base=_registered)
    if path.stem != spec.name:
        raise SpecError(f"invalid baseline spec {path}: field 'name' must equal the file name")
    if (spec.constraint == "none") != (spec.multiplier is None):
        raise SpecError(
            f"invalid baseline spec {path}: field 'multiplier' is required exactly when "
            f"'constraint' is lagrangian or pid"
        )
    return spec


def recorded_baseline(recorded: dict[str, Any]) -> BaselineSpec:
    """The spec back from its JSON dump (a results file's ``provenance.baseline``: lists where
    the spec has tuples). Raises pydantic's ``ValidationError`` for a dump that is no spec."""
    return BaselineSpec.model_validate(lists_to_tuples(recorded))
