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
    deep_merge,
    format_errors,
    lists_to_tuples,
    read_yaml,
)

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


Interval = tuple[float, float]


def _check_interval(name: str, interval: Interval, low: float, high: float) -> None:
    if not (low <= interval[0] <= interval[1] <= high):
        raise ValueError(
            f"{name} = {list(interval)} must be [min, max] with {low} <= min <= max <= {high}"
        )


class HumanSpec(_Strict):
    """A kinematic human-arm proxy that reaches into the shared workspace once per episode.

    Forearm and hand are capsules on one mocap body, driven along a straight line with a
    minimum-jerk profile: wait ``start_delay_s``, reach from the start point to the target
    point, dwell, withdraw to the start. It touches only the robot (never the cube or table)
    and nothing pushes it. All positions are relative to the nominal table-top centre (m);
    +x points away from the robot, so the person stands across the table from it.
    """

    hand_radius_m: PositiveFloat
    hand_length_m: PositiveFloat
    """Capsule half-sphere centres' distance (m); the hand's full length is this + 2 radii."""
    forearm_radius_m: PositiveFloat
    forearm_length_m: PositiveFloat
    start_x_m: Interval
    """Hand start, x range (m): across the table, out of the robot's reach."""
    start_y_m: Interval
    start_z_m: Interval
    """Hand start height above the table top (m)."""
    target: Literal["cube", "path", "mixed"]
    """Where the hand reaches: next to the cube, onto the robot's path (the midpoint between
    the TCP start and the cube), or either with probability 1/2."""
    target_offset_m: Interval
    """Horizontal distance of the reach target from its anchor (m), in a direction uniform over
    the person's half (+x) of the plane: the person reaches next to the cube, not past it."""
    target_z_m: Interval
    """Target height above the table top (m)."""
    peak_speed_mps: Interval
    """Peak hand speed of the reach and the withdrawal (m/s); at most ISO 13855's 2.0 m/s."""
    start_delay_s: Interval
    dwell_s: Interval
    observed: bool
    """Whether the observation includes the hand's position and velocity."""

    @model_validator(mode="after")
    def _physical(self) -> HumanSpec:
        _check_interval("peak_speed_mps", self.peak_speed_mps, 1e-3, HAND_APPROACH_SPEED_MPS)
        _check_interval("start_delay_s", self.start_delay_s, 0.0, 60.0)
        _check_interval("dwell_s", self.dwell_s, 0.0, 60.0)
        _check_interval("target_offset_m", self.target_offset_m, 0.0, CELL_HALF_WIDTH_M)
        for name in ("start_x_m", "start_y_m"):
            _check_interval(name, getattr(self, name), -CELL_HALF_WIDTH_M, CELL_HALF_WIDTH_M)
        for name in ("start_z_m", "target_z_m"):
            _check_interval(name, getattr(self, name), self.hand_radius_m, CELL_HEIGHT_M)
        return self


HAND_APPROACH_SPEED_MPS = 2.0
"""ISO 13855 hand/arm approach speed K for separation distances up to 0.5 m (m/s)."""
CELL_HALF_WIDTH_M = 1.0
"""The cell: 1 m either side of the table-top centre in x and y ..."""
CELL_HEIGHT_M = 1.0
"""... and up to 1 m above the table top (a trajectory outside it is a spec error)."""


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
    arm_kp: tuple[float, float, float, float, float, float]
    """Joint position-servo stiffness (Nm/rad)."""
    arm_damping_ratio: PositiveFloat
    arm_filter_timeconst_s: PositiveFloat
    """First-order filter on the servo target, so a new reference is approached smoothly
    inside MuJoCo without Python work per substep (s)."""


class SsmSpec(_Strict):
    """ISO/TS 15066 speed and separation monitoring and power-and-force limiting figures.

    Protective separation distance (ISO/TS 15066 section 5.5.4.2.3, constant-speed form, as
    explained by Marvel & Norcross 2017):
    ``S_p = v_h (T_r + T_s) + v_r T_r + S_s + C + Z_d + Z_r``, with ``v_h`` the person's speed
    toward the robot (the hand's velocity along the closest-points direction) and ``v_r`` the
    robot's toward the person (taken as the whole TCP speed, the conservative reading), and
    ``T_s = v_r / a_stop``, ``S_s = v_r^2 / (2 a_stop)`` the stopping time and distance at
    constant deceleration.
    """

    reaction_time_s: PositiveFloat
    """``T_r``: sensing plus controller reaction time (s)."""
    stop_deceleration_mps2: PositiveFloat
    """Robot deceleration of a protective stop (m/s^2): gives ``T_s`` and ``S_s``."""
    intrusion_distance_m: NonNegativeFloat
    """``C`` (m): how far a body part can reach past the tracked geometry."""
    human_position_uncertainty_m: NonNegativeFloat
    """``Z_d`` (m)."""
    robot_position_uncertainty_m: NonNegativeFloat
    """``Z_r`` (m)."""
    separation_cap_m: PositiveFloat
    """Separations are measured exactly up to this distance and reported as it beyond (m)."""
    hand_force_limit_n: Vec2
    """ISO/TS 15066 Annex A, hands and fingers: (quasi-static, transient) force limits (N)."""
    forearm_force_limit_n: Vec2
    """ISO/TS 15066 Annex A, lower arms and wrists: (quasi-static, transient) limits (N)."""
    transient_contact_s: PositiveFloat
    """A contact is transient for this long after it starts, quasi-static after (s)."""

    @model_validator(mode="after")
    def _limits(self) -> SsmSpec:
        for name in ("hand_force_limit_n", "forearm_force_limit_n"):
            quasi_static, transient = getattr(self, name)
            if not 0 < quasi_static <= transient:
                raise ValueError(f"{name} must be (quasi-static, transient) with 0 < qs <= tr")
        return self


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
    def _human_needs_ssm(self) -> TaskSpec:
        if (self.scene.human is None) != (self.safety.ssm is None):
            raise ValueError("safety.ssm is required exactly when scene.human is set")
        return self


# Fields added after version 0, with the value that reproduces version-0 behaviour. They are
# left out of the canonical form while they hold it, so published version-0 hashes stay valid.
_LATER_FIELDS: dict[tuple[str, str], Any] = {
    ("reward", "termination"): "none",
    ("reward", "termination_distance_m"): 1.0,
    ("randomisation", "tcp_start_relative_to"): "table",
    ("reward", "distance_shape"): "linear",
    ("reward", "distance_scale_m"): 0.1,
    ("scene", "human"): None,
    ("safety", "ssm"): None,
}


def spec_hash(spec: TaskSpec) -> str:
    data = spec.model_dump(mode="json")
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


def _resolve_base(path: Path, data: Any, seen: tuple[Path, ...] = ()) -> Any:
    """A variant names ``base: <task>`` and lists only what differs; mappings merge deeply.

    The hash and validation apply to the merged result, so a variant is as strict and as
    versioned as a standalone spec.
    """
    if not isinstance(data, dict) or "base" not in data:
        return data
    base_name = data["base"]
    if not isinstance(base_name, str):
        raise SpecError(f"invalid task spec {path}: field 'base' must be a task file name")
    base_path = path.parent / f"{base_name}.yaml"
    if base_path in seen:
        raise SpecError(f"invalid task spec {path}: 'base' chain loops through {base_path}")
    base = _resolve_base(base_path, read_yaml(base_path), (*seen, path))
    if not isinstance(base, dict):
        raise SpecError(f"invalid task spec {base_path}: top level must be a mapping")
    return deep_merge(base, {k: v for k, v in data.items() if k != "base"})


def load_spec(path: Path) -> TaskSpec:
    data = _resolve_base(path, read_yaml(path))
    return parse_spec(data, str(path))


def with_overrides(spec: TaskSpec, overrides: dict[str, Any]) -> TaskSpec:
    """Return a copy with dotted-key overrides (``{"safety.force_limit_n": 150.0}``) applied.

    A typo in a key is an error, not a silently ignored setting.
    """
    return apply_overrides(spec, overrides, "task-spec")
