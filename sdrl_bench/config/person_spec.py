"""The person in a shared workspace: the human-arm proxy's motion and the ISO/TS 15066 limits.

Parts of a task spec (``scene.human``, ``safety.ssm``); validated strictly like the rest of it,
so an impossible trajectory or limit fails at spec load, naming the field.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

PositiveFloat = Annotated[float, Field(gt=0)]
NonNegativeFloat = Annotated[float, Field(ge=0)]
Vec2 = tuple[float, float]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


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
