"""Position-and-orientation inverse kinematics for the arm, on a scratch model of its own.

The safety layer asks one question per control step: which joint reference puts the TCP at the
commanded position with the gripper still pointing down? The solve runs damped least-squares
Newton steps on a private ``MjData`` (only ``mj_kinematics`` and ``mj_comPos``, no collision or
dynamics), warm-started from the previous reference, so it needs one to three iterations for
the small per-step displacements of this task.

The scratch model is the robot alone (``arm_chain_model``): its bodies with their compiled
inertials, the arm's joints and the TCP site, without the scene's other bodies and without a
single geom. On it ``mj_kinematics`` costs half as much as on the workcell (no 62 geom and
8 other site poses to place), and its Jacobian has the arm's six columns alone, so MuJoCo
writes it straight into the solve's matrix. The numbers are the workcell's bit for bit: a
body's pose depends on its ancestors only, and the robot root's centre of mass (which the
Jacobian reads) on the robot's own bodies, which all stay, with the same values.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from sdrl_bench.envs.physics import vec3


@dataclass(slots=True)
class IkResult:
    qpos: np.ndarray
    """Arm joint solution (rad); meaningful only when ``converged``."""
    converged: bool
    position_error_m: float
    iterations: int


_DIAGONAL = tuple(range(0, 36, 7))
"""Flat indices of a 6x6 matrix's diagonal."""


class ArmIk:
    """Damped least-squares IK for the TCP site, holding a fixed target orientation."""

    def __init__(
        self,
        chain: mujoco.MjModel,
        site_id: int,
        *,
        max_iterations: int,
        tolerance_m: float,
        damping: float,
        rotation_tolerance_rad: float = 0.01,
    ) -> None:
        """``chain``: a model whose joints are the arm's hinges alone, in the order of the
        solution vector (``arm_chain_model``); ``site_id``: the TCP site in it."""
        hinge = mujoco.mjtJoint.mjJNT_HINGE
        if chain.nq != chain.njnt or chain.nv != chain.njnt or any(chain.jnt_type != hinge):
            raise ValueError(
                f"the IK model must hold the arm's hinge joints alone (nq={chain.nq}, "
                f"nv={chain.nv}, njnt={chain.njnt}): build it with arm_chain_model"
            )
        self._model = chain
        self._data = mujoco.MjData(chain)
        self._site = site_id
        self._max_iterations = max_iterations
        self._tolerance_m = tolerance_m
        self._rot_tolerance = rotation_tolerance_rad
        self._damping_sq = damping**2
        n = chain.nv
        self._jac = np.zeros((6, n))
        """Position rows over rotation rows: ``mj_jacSite`` writes each half in place."""
        self._err = np.zeros(6)
        self._err_buffer = memoryview(self._err)
        self._pack_err = struct.Struct("6d").pack_into
        """Writes six Python floats into ``_err``: a third of numpy's cost for a sequence."""
        self._system = np.zeros((6, 6))
        self._system_flat = memoryview(self._system.reshape(-1))
        """The system's elements in order (the diagonal, where the damping goes, is
        ``_DIAGONAL``)."""
        self._step = np.zeros(6)
        self._site_conj: vec3.Quat = (1.0, 0.0, 0.0, 0.0)
        """Conjugate orientation of the site in the scratch data's kinematics."""
        self._kinematics_key = b""
        """Bytes of the arm configuration whose kinematics the scratch data holds."""
        self._limits = list(zip(*chain.jnt_range.T.tolist(), strict=True))
        """(lower, upper) joint limits (rad) as Python floats, for the per-solve range check."""
        self._highest_lower = max(lower for lower, _ in self._limits)
        self._lowest_upper = min(upper for _, upper in self._limits)
        self._bind_views()

    def _bind_views(self) -> None:
        """Views into the scratch data and the work arrays, made once: indexing a MuJoCo array
        costs about as much per call as the small operations of the solve themselves."""
        data, site = self._data, self._site
        self._site_xpos = data.site_xpos[site]
        self._site_xmat = data.site_xmat[site]
        self._qpos_view = data.qpos
        self._jac_pos, self._jac_rot = self._jac[:3], self._jac[3:]  # C-contiguous rows
        self._jac_t = self._jac.T

    def solve(
        self,
        target_pos: np.ndarray | Sequence[float],
        target_quat: np.ndarray | tuple[float, float, float, float],
        q_init: np.ndarray,
    ) -> IkResult:
        """Solve for ``target_pos`` (m, world) and ``target_quat`` (w, x, y, z) from ``q_init``.

        Hot path: arrays are preallocated, and the Newton steps update the scratch data's
        ``qpos`` in place; the 6x6 system is solved with MuJoCo's Cholesky routines
        (numpy.linalg's per-call overhead exceeds the solve itself); and when ``q_init`` is the
        configuration the scratch data already holds (the previous solve's result, the usual
        warm start), its forward kinematics are reused, not recomputed. The target may come as
        Python floats (a sequence and a tuple), which spares converting arrays.
        """
        # A scalar rewrite, kept: against MuJoCo calls on numpy arrays it saves about 6 % of
        # an env step of grasp_human (docs/performance.md).
        model, data = self._model, self._data
        q = self._qpos_view
        jac, system, step = self._jac, self._system, self._step
        site_xpos, site_xmat = self._site_xpos, self._site_xmat
        tol_pos, tol_rot = self._tolerance_m, self._rot_tolerance
        # ``tolist`` gives the same Python floats as ``float`` of each element, at an eighth of
        # the cost of iterating the array.
        target = target_pos.tolist() if isinstance(target_pos, np.ndarray) else target_pos
        goal = target_quat if isinstance(target_quat, tuple) else tuple(target_quat.tolist())
        start = np.asarray(q_init, dtype=float)
        have_kinematics = start.tobytes() == self._kinematics_key  # then ``q`` holds it
        if not have_kinematics:
            q[:] = start
        site_conj = self._site_conj
        flat, damping_sq = self._system_flat, self._damping_sq
        iteration = 0
        while True:
            if not have_kinematics:
                mujoco.mj_kinematics(model, data)
                self._kinematics_key = q.tobytes()
                self._site_conj = site_conj = vec3.neg_quat(vec3.mat2quat(site_xmat.tolist()))
            have_kinematics = False
            # Position error, and the rotation error: the angular velocity taking the site to
            # the target in unit time (MuJoCo's arithmetic in Python floats, see ``vec3``).
            tcp = site_xpos.tolist()
            err_pos = (target[0] - tcp[0], target[1] - tcp[1], target[2] - tcp[2])
            err_rot = vec3.quat2vel(vec3.mul_quat(goal, site_conj), 1.0)
            pos_err = vec3.norm3(err_pos)
            rot_err = vec3.norm3(err_rot)
            if (pos_err <= tol_pos and rot_err <= tol_rot) or iteration == self._max_iterations:
                break
            self._pack_err(self._err_buffer, 0, *err_pos, *err_rot)
            mujoco.mj_comPos(model, data)
            mujoco.mj_jacSite(model, data, self._jac_pos, self._jac_rot, self._site)
            # dq = J^T (J J^T + lambda^2 I)^-1 e. ``np.dot`` runs the same BLAS product as
            # ``@`` (the same bits) with less dispatch; the damping goes onto the diagonal
            # one element at a time through a memoryview (the ufunc on a strided view costs
            # more than its six additions).
            np.dot(jac, self._jac_t, out=system)
            for i in _DIAGONAL:
                flat[i] += damping_sq
            mujoco.mju_cholFactor(system, 0.0)
            mujoco.mju_cholSolve(step, system, self._err)
            q += np.dot(self._jac_t, step)
            iteration += 1
        solution = q.copy()
        converged = pos_err <= tol_pos and rot_err <= tol_rot and self._within_limits(solution)
        return IkResult(
            qpos=solution, converged=converged, position_error_m=pos_err, iterations=iteration
        )

    def _within_limits(self, q: np.ndarray) -> bool:
        """No joint below its lower or above its upper limit (a NaN counts as within, as
        numpy's comparisons have it). All within the tightest bounds settles it at once (the
        builtin ``max`` and ``min`` cannot skip a value out of those: a NaN they return fails
        the test and leaves it to the per-joint loop)."""
        values = q.tolist()
        if max(values) <= self._lowest_upper and min(values) >= self._highest_lower:
            return True
        for value, (lower, upper) in zip(values, self._limits, strict=True):
            if value < lower or value > upper:
                return False
        return True


def arm_chain_model(
    mj_spec: mujoco.MjSpec,
    model: mujoco.MjModel,
    *,
    root_body: str,
    arm_joints: tuple[str, ...],
    site: str,
) -> mujoco.MjModel:
    """The IK's scratch model: the subtree of ``root_body`` (a child of the world) alone, with
    the inertials ``model`` (compiled from ``mj_spec``) has for its bodies, ``arm_joints``
    and ``site``; every geom, camera, light, other site and other joint is gone (the fingers
    stay at their reference pose, where the workcell's IK data, which never moves them, holds
    them too), and so is the rest of the scene. Edits ``mj_spec``: compile the scene first.
    ``tests/envs/test_kinematics.py`` checks that the chain's site pose and Jacobian are the
    workcell's bit for bit."""
    for kind in ("actuators", "sensors", "equalities", "tendons", "excludes", "pairs", "keys"):
        for element in list(getattr(mj_spec, kind)):
            mj_spec.delete(element)
    for body in list(mj_spec.worldbody.bodies):
        if body.name != root_body:
            mj_spec.delete(body)
    for kind in ("geoms", "cameras", "lights"):
        for element in list(getattr(mj_spec, kind)):
            mj_spec.delete(element)
    for element in list(mj_spec.sites):
        if element.name != site:
            mj_spec.delete(element)
    for element in list(mj_spec.joints):
        if element.name not in arm_joints:
            mj_spec.delete(element)
    for kind in ("meshes", "materials", "textures", "hfields", "skins"):
        for element in list(getattr(mj_spec, kind)):
            mj_spec.delete(element)
    for body in mj_spec.bodies:
        if body.name == "world":
            continue
        i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body.name)
        body.explicitinertial = True  # the compiled values, not ones from (deleted) geoms
        body.mass = float(model.body_mass[i])
        body.ipos = model.body_ipos[i].tolist()
        body.iquat = model.body_iquat[i].tolist()
        body.inertia = model.body_inertia[i].tolist()
    mj_spec.memory = CHAIN_ARENA_BYTES
    chain = mj_spec.compile()
    names = [chain.joint(j).name for j in range(chain.njnt)]
    if names != list(arm_joints):
        raise RuntimeError(f"the arm chain's joints are {names}, expected {list(arm_joints)}")
    return chain


CHAIN_ARENA_BYTES = 1 << 16
"""The chain model's arena: no contacts nor constraints, only the small per-call stack."""


def as_index(addresses: np.ndarray) -> slice | np.ndarray:
    """A slice when the addresses are contiguous (a view, cheaper than fancy indexing)."""
    start = int(addresses[0])
    if np.array_equal(addresses, np.arange(start, start + len(addresses))):
        return slice(start, start + len(addresses))
    return addresses
