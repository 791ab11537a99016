"""MuJoCo's small vector and quaternion routines, in Python floats, for the per-step path.

Each ``mujoco.mju_*`` call from Python costs about 5,000 instructions of binding overhead
(argument conversion, array wrapping) around a dozen of arithmetic; a control step of
``grasp_human`` made some twenty of them. These functions do the same IEEE double operations
in the same order as MuJoCo 3.3's C code (``engine_util_blas.c``, ``engine_util_spatial.c``),
so they return the very same bits; ``tests/envs/test_vec3.py`` checks that against ``mujoco``
on random and on the task's own inputs, so a MuJoCo release that changes its arithmetic fails
there, not silently in a trajectory.

Vectors are tuples or lists of Python floats; quaternions are (w, x, y, z).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco

MIN_VALUE = float(mujoco.mjMINVAL)
"""MuJoCo's ``mjMINVAL`` (1e-15): below it a norm counts as zero."""
PI = float(mujoco.mjPI)

Quat = tuple[float, float, float, float]
Vec3 = tuple[float, float, float]


def norm3(v: Sequence[float]) -> float:
    """``mju_norm3``: Euclidean length."""
    return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


def dist3(a: Sequence[float], b: Sequence[float]) -> float:
    """``mju_dist3``: distance between two points."""
    d0, d1, d2 = a[0] - b[0], a[1] - b[1], a[2] - b[2]
    return math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


def mat2quat(m: Sequence[float]) -> Quat:
    """``mju_mat2Quat``: unit quaternion of a row-major 3x3 rotation matrix."""
    m0, m1, m2, m3, m4, m5, m6, m7, m8 = m
    if m0 + m4 + m8 > 0:
        w = 0.5 * math.sqrt(1 + m0 + m4 + m8)
        x, y, z = 0.25 * (m7 - m5) / w, 0.25 * (m2 - m6) / w, 0.25 * (m3 - m1) / w
    elif m0 > m4 and m0 > m8:
        x = 0.5 * math.sqrt(1 + m0 - m4 - m8)
        w, y, z = 0.25 * (m7 - m5) / x, 0.25 * (m1 + m3) / x, 0.25 * (m2 + m6) / x
    elif m4 > m8:
        y = 0.5 * math.sqrt(1 - m0 + m4 - m8)
        w, x, z = 0.25 * (m2 - m6) / y, 0.25 * (m1 + m3) / y, 0.25 * (m5 + m7) / y
    else:
        z = 0.5 * math.sqrt(1 - m0 - m4 + m8)
        w, x, y = 0.25 * (m3 - m1) / z, 0.25 * (m2 + m6) / z, 0.25 * (m5 + m7) / z
    # mju_normalize4
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    if norm < MIN_VALUE:
        return (1.0, 0.0, 0.0, 0.0)
    if abs(norm - 1) > MIN_VALUE:
        inv = 1 / norm
        return (w * inv, x * inv, y * inv, z * inv)
    return (w, x, y, z)


def neg_quat(q: Quat) -> Quat:
    """``mju_negQuat``: the conjugate (the inverse rotation of a unit quaternion)."""
    return (q[0], -q[1], -q[2], -q[3])


def mul_quat(a: Quat, b: Quat) -> Quat:
    """``mju_mulQuat``: the Hamilton product ``a * b``."""
    a0, a1, a2, a3 = a
    b0, b1, b2, b3 = b
    return (
        a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
        a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
        a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1,
        a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0,
    )


def quat2vel(q: Quat, dt: float) -> tuple[float, float, float]:
    """``mju_quat2Vel``: the angular velocity (rad/s) that turns by ``q`` in ``dt`` (s)."""
    x, y, z = q[1], q[2], q[3]
    sin_half = math.sqrt(x * x + y * y + z * z)  # mju_normalize3 of the axis
    if sin_half < MIN_VALUE:
        x, y, z = 1.0, 0.0, 0.0
    else:
        inv = 1 / sin_half
        x, y, z = x * inv, y * inv, z * inv
    speed = 2 * math.atan2(sin_half, q[0])
    if speed > PI:
        speed -= 2 * PI
    speed /= dt
    return (x * speed, y * speed, z * speed)
