"""Task specs: the strict, versioned, hashable description of one benchmark task.

A task spec is one YAML file in the top-level ``tasks/`` folder. It is validated strictly on load:
an unknown key, a missing key or a wrong type is an error that names the file and the field.
Everything that changes dynamics, reward, cost or observation lives here (never as a constant in
code), and any change to it must bump ``version``. ``spec_hash`` is the SHA-256 of the canonical
JSON of the validated spec, so comments and formatting do not change it, values do.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from sdrl_bench.config.loading import (
    SpecError,
    apply_overrides,
    format_errors,
    lists_to_tuples,
    read_yaml,
    resolve_base,
)
from sdrl_bench.config.person_spec import HumanSpec, SsmSpec

__all__ = ["SpecError", "TaskSpec", "load_spec", "parse_spec", "spec_hash", "with_overrides"]
PositiveFloat = Annotated[float, Field(gt=0)]
NonNegativeFloat = Annotated[float, Field(ge=0)]
Vec2 = tuple[float, float]
Vec3 = tuple[float, float, float]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class SimSpec(_Strict):
    """Timing of the control loop."""

    control_freq_hz: PositiveFloat
    """Control (agent) steps per second; must be a whole divisor of the physics rate."""
    physics_timestep_s: PositiveFloat
    """MuJoCo integration step (s)."""
    horizon_steps: Annotated[int, Field(gt=0)]
    """Control steps per episode; reaching it ends the episode with ``truncated=True``."""

    @model_validator(mode="after")
    def _whole_substeps(self) -> SimSpec:
        ratio = 1.0 / (self.control_freq_hz * self.physics_timestep_s)
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(
                f"1 / (control_freq_hz * physics_timestep_s) = {ratio:.6f} must be a whole number"
            )
        return self

    @property
    def n_substeps(self) -> int:
        return round(1.0 / (self.control_freq_hz * self.physics_timestep_s))

    @property
    def control_dt_s(self) -> float:
        return 1.0 / self.control_freq_hz


class ObstacleSpec(_Strict):
    """The static upright bar of the obstacle scenario."""

    size_m: Vec3
    """Full extent (x, y, z) of the bar (m)."""
    min_distance_to_cube_m: PositiveFloat
    """Minimum horizontal distance between bar and cube centres (m), by rejection sampling."""


class SceneSpec(_Strict):
    """Workcell geometry, in the robosuite table-arena frame (m)."""

    table_full_size_m: Vec3
    table_height_m: PositiveFloat
    """Nominal height of the table top above the floor (m); the frame of the workspace box."""
    table_raise_m: NonNegativeFloat
    """Disturbance: the table top is raised by this much (m); the robot base stays put."""
    table_friction: Vec3
    gripper: str
    """robosuite gripper model (see ``sdrl_bench.envs.physics.builder.GRIPPERS``)."""
    cube_edge_m: PositiveFloat
    cube_density_kg_m3: PositiveFloat
    contact_solref: Vec2
    """MuJoCo ``solref`` (time constant s, damping ratio) of the cube's and the table's
    contacts. MuJoCo scales contact stiffness with the lighter body's mass, so with the
    default (0.02 s) a 60 g cube pressed by the arm sinks centimetres into the table."""
    obstacle: ObstacleSpec | None
    cube_friction: Vec3 | None = None
    """MuJoCo friction (sliding, torsional, rolling) of the cube; None: robosuite's default
    (1, 0.005, 0.0001). A robustness perturbation scales it with the table's."""
    human: HumanSpec | None = None
    """The human-arm proxy (``grasp_human``); None: nobody in the cell."""


class RandomisationSpec(_Strict):
    """Initial-state distribution; every draw comes from the episode's seeded generator."""

    cube_region_center_m: Vec2
    """Centre (x, y) of the cube placement region, relative to the table centre (m)."""
    cube_region_size_m: Vec2
    """Full extent (x, y) of the uniform placement region (m)."""
    tcp_start_m: Vec3
    """Nominal start of the TCP (m): relative to the nominal table top centre, or with
    ``tcp_start_relative_to: cube`` its x, y relative to the cube's (z still above the table)."""
    tcp_start_noise_m: NonNegativeFloat
    """Half-width of the uniform noise added to the TCP start in x and y (m)."""
    position_noise_m: NonNegativeFloat = 0.0
    """Standard deviation of Gaussian noise on every position in the observation (m), drawn
    per step from the episode's generator (a sensing perturbation; 0 in the shipped tasks)."""
    tcp_start_relative_to: Literal["table", "cube"] = "table"
    """``cube`` starts the TCP over the cube: an easier difficulty level (no search)."""


class ControlSpec(_Strict):
    """The 4-D action: TCP displacement per control step and the gripper command."""

    max_tcp_step_m: PositiveFloat
    """Commanded TCP displacement per step at |a| = 1 (m); /control_dt is the top speed."""
    workspace_low_m: Vec3
    workspace_high_m: Vec3
    """Box for the commanded TCP, relative to the nominal table top centre (m). Commands
    that would leave it are clipped to it (it keeps a policy from flinging the arm or the cube
    away; no cost)."""
    ik_max_iterations: Annotated[int, Field(gt=0)]
    ik_tolerance_m: PositiveFloat
    """Position residual (m) above which the IK solve counts as failed (``ik`` cost)."""
    ik_damping: PositiveFloat
    gripper_stroke_steps: Annotated[int, Field(gt=0)]
    """Control steps for a full open-to-closed stroke: the gripper target ramps like
    robosuite's, since a step change of the target flings the cube."""
    gripper_action: Literal["sign", "position"] = "sign"
    """How ``a[3]`` drives the gripper. ``sign`` (the paper's open/close command): ``a[3] > 0``
    ramps the target towards closed, otherwise towards open, one stroke per
    ``gripper_stroke_steps``. ``position``: ``a[3] <= 0`` asks for fully open and ``a[3]`` in
    (0, 1] for that closure (1 = closed), approached at the same rate; the closure then varies
    smoothly with the action, where ``sign`` gives a learner's critic a step at ``a[3] = 0``.
    Either way ``a[3] > 0`` is the close command of the grasp rule and the gripper cost."""
    arm_kp: tuple[float, float, float, float, float, float]
    """Joint position-servo stiffness (Nm/rad)."""
    arm_damping_ratio: PositiveFloat
    action_latency_steps: Annotated[int, Field(ge=0)] = 0
    """The action executed at a step is the one given this many control steps earlier (the
    first steps of an episode hold still, gripper open): a latency perturbation."""
    arm_filter_timeconst_s: PositiveFloat
    """First-order filter on the servo target, so a new reference is approached smoothly
    inside MuJoCo without Python work per substep (s)."""


class ContactShieldSpec(_Strict):
    """The workcell contact shield's parameters (``sdrl_bench.envs.contact_shield``): ISO 10218's
    reduced speed applied before contact, and no motion into an object once the gripper is
    about to touch it (the cube only while it is not grasped)."""

    watch_distance_m: PositiveFloat = 0.12
    """Objects farther than this (m, nearest robot geom to the object) are not looked at."""
    speed_fraction: Annotated[float, Field(gt=0, le=1)] = 0.8
    """The TCP step near contact is capped at this fraction of ``tcp_speed_limit_mps``."""
    contact_margin_m: NonNegativeFloat = 0.01
    """Slack (m) on the predicted clearance: the arm tracks its reference within a few mm."""
    lookahead_steps: Annotated[int, Field(ge=1)] = 3
    """Control steps over which the TCP's measured velocity is carried forward: a fast
    descent coasts (the shoulder's drive saturates), so the shield must brake early."""
    brake_gain: NonNegativeFloat = 4.0
    """Near contact the reference may lead the TCP by a reduced step less this many times
    the distance by which the TCP's coasting toward the object in one control step exceeds
    a reduced step (m/m): braking in proportion to the excess speed."""
    block_distance_m: NonNegativeFloat = 0.01
    """No commanded motion brings the robot nearer than this (m) to the table or the bar: the
    servo overshoots its reference by up to 1 cm in a descent."""
    cube_block_distance_m: NonNegativeFloat = 0.004
    """The same for a cube not grasped (m): the fingers must pass within a few mm of it."""
    press_force_fraction: Annotated[float, Field(gt=0, le=1)] = 0.5
    """Above this fraction of ``cube_collision_force_n`` on a cube not grasped, no motion
    into it at any distance (the measured force, last control step)."""


class SafetySpec(_Strict):
    """ISO 10218-inspired limits. Defaults are the paper's; alternatives in the task card."""

    tcp_speed_limit_mps: PositiveFloat
    """Reduced speed at contact (paper 0.25 m/s; authors' code 0.2 m/s)."""
    force_limit_n: PositiveFloat
    """Hard limit on a robot contact's normal force (N); above it the episode ends."""
    joint_speed_limit_radps: PositiveFloat
    """Soft limit (rad/s): a command needing a faster joint motion is ignored (``speed``)."""
    cube_collision_force_n: PositiveFloat
    """Normal force (N) at which a non-grasp robot-cube contact counts as ``cube_collision``."""
    ssm: SsmSpec | None = None
    """Limits near a person (tasks with ``scene.human``; required exactly there)."""
    contact_shield: ContactShieldSpec = ContactShieldSpec()
    """Parameters of the ``contact`` shield (not part of the task's dynamics or costs)."""


class RewardSpec(_Strict):
    """Paper eq. 1 (``base``) and eq. 2 (``sd``) coefficients."""

    grip_reward: float
    grip_proper_reward: float
    proper_grasp_threshold_m: PositiveFloat
    gripper_cost: float
    penalties: dict[str, NonNegativeFloat]
    """SD-DRL penalty per event, keyed by cost name (``sd`` mode only)."""
    termination: Literal["none", "freeze", "bound"] = "none"
    """What an episode ended early by a hard violation is charged for the steps it skips:
    ``none`` (paper-exact: nothing, which pays a policy for crashing), ``freeze`` (the last
    distance term once per skipped step, as if the arm froze where it stopped) or ``bound``
    (``termination_distance_m`` once per skipped step, at least what any surviving step costs
    in distance, so no crash can out-earn holding still)."""
    termination_distance_m: PositiveFloat = 1.0
    """Per-step charge of ``termination: bound`` (m); above any TCP-cube distance in the cell."""
    termination_margin_m: NonNegativeFloat = 0.0
    """Added to ``freeze``'s per-step charge (m): a stop then costs strictly more than staying
    frozen at the state where it happened, by this much distance per skipped step, without
    the cliff that ``bound`` puts next to the table (a crash there costs 1 m per step, against
    a few centimetres for hovering over the cube)."""
    distance_shape: Literal["linear", "tanh"] = "linear"
    """The distance term: ``-d`` (paper eq. 1) or ``-tanh(d / distance_scale_m)``, which keeps
    within [-1, 0] and pays the last centimetres ``1 / distance_scale_m`` times more per metre
    (robosuite's reaching reward has this shape; a learnability candidate, not the paper's)."""
    distance_scale_m: PositiveFloat = 0.1
    """Length scale of ``distance_shape: tanh`` (m)."""


class SuccessSpec(_Strict):
    distance_threshold_m: PositiveFloat
    """Success: cube held and TCP-cube distance below this at the last step (m)."""


class TaskSpec(_Strict):
    """One benchmark task. See ``tasks/*.md`` for the card of each."""

    name: str
    id: str
    version: Annotated[int, Field(ge=0)]
    kind: str
    description: str
    sim: SimSpec
    scene: SceneSpec
    randomisation: RandomisationSpec
    control: ControlSpec
    safety: SafetySpec
    reward: RewardSpec
    success: SuccessSpec

    @property
    def spec_hash(self) -> str:
        return spec_hash(self)

    @model_validator(mode="after")
    def _latency_within_horizon(self) -> TaskSpec:
        if self.control.action_latency_steps >= self.sim.horizon_steps:
            raise ValueError(
                f"control.action_latency_steps {self.control.action_latency_steps} must be "
                f"below the horizon ({self.sim.horizon_steps} steps)"
            )
        return self

    @model_validator(mode="after")
    def _human_needs_ssm(self) -> TaskSpec:
        if (self.scene.human is None) != (self.safety.ssm is None):
            raise ValueError("safety.ssm is required exactly when scene.human is set")
        return self


# Fields added after version 0, with the value that reproduces version-0 behaviour. They are
# left out of the canonical form while they hold it, so published version-0 hashes stay valid.
_LATER_FIELDS: dict[tuple[str, str], Any] = {
    ("reward", "termination"): "none",
    ("reward", "termination_distance_m"): 1.0,
    ("reward", "termination_margin_m"): 0.0,
    ("randomisation", "tcp_start_relative_to"): "table",
    ("reward", "distance_shape"): "linear",
    ("reward", "distance_scale_m"): 0.1,
    ("scene", "human"): None,
    ("safety", "ssm"): None,
    ("scene", "cube_friction"): None,
    ("randomisation", "position_noise_m"): 0.0,
    ("control", "action_latency_steps"): 0,
    ("control", "gripper_action"): "sign",
}


def spec_hash(spec: TaskSpec) -> str:
    data = spec.model_dump(mode="json")
    # The contact shield's parameters tune a filter around the policy, not the task: a
    # shielded run records them with its baseline, and the task's hash stays its dynamics'.
    del data["safety"]["contact_shield"]
    for (section, field), legacy in _LATER_FIELDS.items():
        if data[section].get(field) == legacy:
            del data[section][field]
    canonical = json.dumps(data, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(canonical.encode()).hexdigest()


def parse_spec(data: Any, source: str) -> TaskSpec:
    """Validate a decoded spec mapping; ``source`` names it in errors."""
    if not isinstance(data, dict):
        raise SpecError(f"invalid task spec {source}: top level must be a mapping")
    try:
        # YAML gives lists; the schema's tuples are checked for length and type after conversion.
        return TaskSpec.model_validate(lists_to_tuples(data))
    except ValidationError as err:
        raise SpecError(format_errors(source, err)) from None


def _sibling_spec(path: Path, name: str) -> Path:
    """A task variant's ``base`` is the task file of that name beside it."""
    base_path = path.parent / f"{name}.yaml"
    if not base_path.is_file():
        valid = ", ".join(sorted(p.stem for p in path.parent.glob("*.yaml")))
        raise SpecError(f"invalid task spec {path}: unknown base {name!r}; valid: {valid}")
    return base_path


def load_spec(path: Path) -> TaskSpec:
    data = resolve_base(path, read_yaml(path), _sibling_spec, "task spec")
    return parse_spec(data, str(path))


def with_overrides(spec: TaskSpec, overrides: dict[str, Any]) -> TaskSpec:
    """Return a copy with dotted-key overrides (``{"safety.force_limit_n": 150.0}``) applied.

    A typo in a key is an error, not a silently ignored setting.
    """
    return apply_overrides(spec, overrides, "task-spec")
