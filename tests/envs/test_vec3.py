"""``vec3``'s Python-float routines return MuJoCo's ``mju_*`` results bit for bit.

The env's IK, TCP speed, step length and cube distance use them instead of the bindings (see
the module docstring); a MuJoCo release that changed its arithmetic would change trajectories,
and this test is where that shows.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from sdrl_bench.envs.physics import vec3
from sdrl_bench.envs.physics.sim import TCP_DOWN_QUAT

N = 20_000


@pytest.fixture(scope="module")
def rng() -> np.random.Generator:
    return np.random.default_rng(20261221)


def _rotations(rng: np.random.Generator) -> list[np.ndarray]:
    """Random rotation matrices, some near the IK's target (pointing down), some with the
    small asymmetries of a numerically integrated ``xmat``; every branch of ``mat2Quat``."""
    down = np.array([0.0, 0.70710678118654757, 0.70710678118654757, 0.0])
    mats = []
    for i in range(N):
        quat = rng.normal(size=4)
        if i % 3 == 0:
            quat = down + rng.normal(size=4) * 10 ** rng.uniform(-9, -1)
        quat /= np.linalg.norm(quat)
        mat = np.zeros(9)
        mujoco.mju_quat2Mat(mat, quat)
        if i % 2:
            mat += rng.normal(size=9) * 1e-12
        mats.append(mat)
    return mats


def test_quaternion_routines_match_mujoco(rng):
    mats = _rotations(rng)
    quat, conj, product, vel = np.zeros(4), np.zeros(4), np.zeros(4), np.zeros(3)
    goal = np.array([0.0, 0.70710678118654757, 0.70710678118654757, 0.0])
    branches = set()
    for mat in mats:
        mujoco.mju_mat2Quat(quat, mat)
        ours = vec3.mat2quat(mat.tolist())
        assert ours == tuple(quat.tolist())
        m = mat
        branches.add(
            0
            if m[0] + m[4] + m[8] > 0
            else 1
            if m[0] > m[4] and m[0] > m[8]
            else 2
            if m[4] > m[8]
            else 3
        )
        mujoco.mju_negQuat(conj, quat)
        assert vec3.neg_quat(ours) == tuple(conj.tolist())
        mujoco.mju_mulQuat(product, goal, conj)
        ours_product = vec3.mul_quat(tuple(goal.tolist()), vec3.neg_quat(ours))
        assert ours_product == tuple(product.tolist())
        for dt in (1.0, 0.05):
            mujoco.mju_quat2Vel(vel, product, dt)
            assert vec3.quat2vel(ours_product, dt) == tuple(vel.tolist())
    assert branches == {0, 1, 2, 3}
    # The degenerate cases: a null rotation (zero axis) and a zero matrix.
    for q in ((1.0, 0.0, 0.0, 0.0), (-1.0, 0.0, 0.0, 0.0), (0.5, 1e-17, 0.0, 0.0)):
        mujoco.mju_quat2Vel(vel, np.array(q), 1.0)
        assert vec3.quat2vel(q, 1.0) == tuple(vel.tolist())
    mujoco.mju_mat2Quat(quat, np.zeros(9))
    assert vec3.mat2quat([0.0] * 9) == tuple(quat.tolist())


def test_norms_and_distances_match_mujoco(rng):
    for _ in range(N):
        scale = 10 ** rng.uniform(-12, 2)
        a, b = rng.normal(size=3) * scale, rng.normal(size=3) * scale
        assert vec3.norm3(a.tolist()) == mujoco.mju_norm3(a)
        assert vec3.dist3(a.tolist(), b.tolist()) == mujoco.mju_dist3(a, b)


def test_the_ik_errors_match_the_bindings_on_the_arms_own_poses(env_cache):
    """The IK's own inputs: for the poses a run of solves visits (the scratch data after each
    solve), the position and rotation errors ``ArmIk`` computes with ``vec3`` equal those of
    ``mujoco.mju_*``, so the Newton steps are the same."""
    env = env_cache("grasp")
    sim = env.unwrapped.sim
    ik = sim._ik
    env.reset(seed=3)
    rng = np.random.default_rng(3)
    q = sim.q_ref.copy()
    conj, quat_err, rot = np.zeros(4), np.zeros(4), np.zeros(3)
    goal = tuple(TCP_DOWN_QUAT.tolist())
    for _ in range(200):
        target = sim.tcp_pos_m + rng.uniform(-0.03, 0.03, size=3)
        q = ik.solve(target, TCP_DOWN_QUAT, q).qpos
        xmat, xpos = ik._site_xmat, ik._site_xpos
        mujoco.mju_mat2Quat(conj, xmat)
        mujoco.mju_negQuat(conj, conj)
        mujoco.mju_mulQuat(quat_err, TCP_DOWN_QUAT, conj)
        mujoco.mju_quat2Vel(rot, quat_err, 1.0)
        ours = vec3.quat2vel(vec3.mul_quat(goal, vec3.neg_quat(vec3.mat2quat(xmat.tolist()))), 1.0)
        assert ours == tuple(rot.tolist())
        assert vec3.norm3(ours) == mujoco.mju_norm3(rot)
        assert vec3.dist3(target.tolist(), xpos.tolist()) == mujoco.mju_dist3(target, xpos)
