"""The IK's scratch model (the robot alone) against the workcell it stands for."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from sdrl_bench.envs.physics.kinematics import ArmIk
from sdrl_bench.envs.physics.sim import TCP_DOWN_QUAT


@pytest.mark.parametrize("task", ["grasp", "grasp_human"])
def test_the_chain_model_gives_the_workcells_site_pose_and_jacobian_bit_for_bit(env_cache, task):
    """For arm configurations near the home pose and anywhere in the joint ranges, the TCP
    site's position, orientation and arm Jacobian computed on ``ik_model`` are those of the
    full workcell model, with the fingers at rest as in a fresh ``MjData``."""
    sim = env_cache(task).unwrapped.sim
    index = sim.index
    full, chain = sim.model, index.ik_model
    assert chain.ngeom == 0 and chain.nsite == 1 and chain.nv == 6
    assert chain.nbody < full.nbody
    full_data, chain_data = mujoco.MjData(full), mujoco.MjData(chain)
    full_jacp, full_jacr = np.zeros((3, full.nv)), np.zeros((3, full.nv))
    chain_jacp, chain_jacr = np.zeros((3, 6)), np.zeros((3, 6))
    rng = np.random.default_rng(0)
    low, high = chain.jnt_range.T
    for i in range(400):
        if i % 2:
            q = index.init_arm_qpos + rng.normal(0.0, 0.3, size=6)
        else:
            q = rng.uniform(np.maximum(low, -2 * np.pi), np.minimum(high, 2 * np.pi))
        full_data.qpos[index.arm_qpos_adr] = q
        chain_data.qpos[:] = q
        for model, data, jacp, jacr, site in (
            (full, full_data, full_jacp, full_jacr, index.tcp_site),
            (chain, chain_data, chain_jacp, chain_jacr, index.ik_site),
        ):
            mujoco.mj_kinematics(model, data)
            mujoco.mj_comPos(model, data)
            mujoco.mj_jacSite(model, data, jacp, jacr, site)
        assert np.array_equal(
            full_data.site_xpos[index.tcp_site], chain_data.site_xpos[index.ik_site]
        )
        assert np.array_equal(
            full_data.site_xmat[index.tcp_site], chain_data.site_xmat[index.ik_site]
        )
        assert np.array_equal(full_jacp[:, index.arm_dof_adr], chain_jacp)
        assert np.array_equal(full_jacr[:, index.arm_dof_adr], chain_jacr)
    assert np.array_equal(chain.jnt_range, full.jnt_range[full.dof_jntid[index.arm_dof_adr]])


def test_the_ik_writes_the_jacobian_in_place_and_refuses_a_model_with_other_joints(env_cache):
    """``mj_jacSite`` fills the solve's own matrix (a copy would leave it zero), and the
    workcell model, whose joints are not the arm's alone, is refused with the reason."""
    sim = env_cache("grasp").unwrapped.sim
    ik = sim._ik
    env_cache("grasp").reset(seed=0)
    target = sim.tcp_pos_m + np.array([0.02, -0.01, 0.01])
    result = ik.solve(target, TCP_DOWN_QUAT, sim.q_ref)
    assert result.iterations >= 1 and np.any(ik._jac != 0.0)
    with pytest.raises(ValueError, match="arm's hinge joints alone"):
        ArmIk(sim.model, sim.index.tcp_site, max_iterations=5, tolerance_m=1e-4, damping=0.05)
