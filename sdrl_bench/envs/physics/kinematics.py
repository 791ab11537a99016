"""Position-and-orientation inverse kinematics for the arm, on a scratch copy of the model state.

The safety layer asks one question per control step: which joint reference puts the TCP at the
commanded position with the gripper still pointing down? The solve runs damped least-squares
Newton steps on a private ``MjData`` (only ``mj_kinematics`` and ``mj_comPos``, no collision or
dynamics), warm-started from the previous reference, so it needs one to three iterations for
the small per-step displacements of this task.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np


@dataclass(frozen=True)
class IkResult:
    qpos: np.ndarray
    """Arm joint solution (rad); meaningful only when ``converged``."""
    converged: bool
    position_error_m: float
    iterations: int


class ArmIk:
    """Damped least-squares IK for the TCP site, holding a fixed target orientation."""

    def __init__(
        self,
        model: mujoco.MjModel,
        qpos_adr: np.ndarray,
        dof_adr: np.ndarray,
        site_id: int,
        *,
        max_iterations: int,
        tolerance_m: float,
        damping: float,
        rotation_tolerance_rad: float = 0.01,
    ) -> None:
        self._model = model
        self._data = mujoco.MjData(model)
        self._qpos_adr = np.asarray(qpos_adr)
        self._dof_adr = np.asarray(dof_adr)
        self._site = site_id
        self._max_iterations = max_iterations
        self._tolerance_m = tolerance_m
        self._rot_tolerance = rotation_tolerance_rad
        self._damping_sq = damping**2
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))
        self._jac = np.zeros((6, len(dof_adr)))
        self._err = np.zeros(6)
        self._system = np.zeros((6, 6))
        self._step = np.zeros(6)
        self._site_conj = np.zeros(4)
        self._quat_err = np.zeros(4)
        self._kinematics_key = b""
        """Bytes of the arm configuration whose kinematics the scratch data holds."""
        self._qpos = as_index(self._qpos_adr)
        self._dofs = as_index(self._dof_adr)
        lo = model.jnt_range[model.dof_jntid[self._dof_adr], 0]
        hi = model.jnt_range[model.dof_jntid[self._dof_adr], 1]
        self._lower, self._upper = lo.copy(), hi.copy()

    def forward(self, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """TCP position (m) and orientation matrix at the arm configuration ``qpos``."""
        data = self._data
        data.qpos[self._qpos_adr] = qpos
        mujoco.mj_kinematics(self._model, data)
        return data.site_xpos[self._site].copy(), data.site_xmat[self._site].reshape(3, 3).copy()

    def solve(
        self, target_pos: np.ndarray, target_quat: np.ndarray, q_init: np.ndarray
    ) -> IkResult:
        """Solve for ``target_pos`` (m, world) and ``target_quat`` (w, x, y, z) from ``q_init``.

        Hot path: arrays are preallocated; the 6x6 system is solved with MuJoCo's Cholesky
        routines (numpy.linalg's per-call overhead exceeds the solve itself); and when
        ``q_init`` is the configuration the scratch data already holds (the previous solve's
        result, the usual warm start), its forward kinematics are reused, not recomputed.
        """
        model, data, site = self._model, self._data, self._site
        q = np.array(q_init, dtype=float)
        err, jac, system, step = self._err, self._jac, self._system, self._step
        site_conj, quat_err = self._site_conj, self._quat_err
        tol_pos, tol_rot = self._tolerance_m, self._rot_tolerance
        have_kinematics = q.tobytes() == self._kinematics_key
        iteration = 0
        while True:
            if not have_kinematics:
                data.qpos[self._qpos] = q
                mujoco.mj_kinematics(model, data)
                self._kinematics_key = q.tobytes()
                mujoco.mju_mat2Quat(site_conj, data.site_xmat[site])
                mujoco.mju_negQuat(site_conj, site_conj)
            have_kinematics = False
            np.subtract(target_pos, data.site_xpos[site], out=err[:3])
            # Rotation error: the angular velocity taking the site to the target in unit time.
            mujoco.mju_mulQuat(quat_err, target_quat, site_conj)
            mujoco.mju_quat2Vel(err[3:], quat_err, 1.0)
            pos_err = mujoco.mju_norm3(err[:3])
            rot_err = mujoco.mju_norm3(err[3:])
            if (pos_err <= tol_pos and rot_err <= tol_rot) or iteration == self._max_iterations:
                break
            mujoco.mj_comPos(model, data)
            mujoco.mj_jacSite(model, data, self._jacp, self._jacr, site)
            jac[:3] = self._jacp[:, self._dofs]
            jac[3:] = self._jacr[:, self._dofs]
            # dq = J^T (J J^T + lambda^2 I)^-1 e
            np.matmul(jac, jac.T, out=system)
            system.flat[::7] += self._damping_sq
            mujoco.mju_cholFactor(system, 0.0)
            mujoco.mju_cholSolve(step, system, err)
            q += jac.T @ step
            iteration += 1
        converged = (
            pos_err <= tol_pos
            and rot_err <= tol_rot
            and not ((q < self._lower) | (q > self._upper)).any()
        )
        return IkResult(qpos=q, converged=converged, position_error_m=pos_err, iterations=iteration)


def as_index(addresses: np.ndarray) -> slice | np.ndarray:
    """A slice when the addresses are contiguous (a view, cheaper than fancy indexing)."""
    start = int(addresses[0])
    if np.array_equal(addresses, np.arange(start, start + len(addresses))):
        return slice(start, start + len(addresses))
    return addresses
