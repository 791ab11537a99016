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

from sdrl_bench.envs.physics import vec3


@dataclass(slots=True)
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
        self._system_diagonal = self._system.reshape(-1)[:: self._system.shape[0] + 1]
        """A view of the system's diagonal (where the damping goes)."""
        self._step = np.zeros(6)
        self._site_conj: vec3.Quat = (1.0, 0.0, 0.0, 0.0)
        """Conjugate orientation of the site in the scratch data's kinematics."""
        self._kinematics_key = b""
        """Bytes of the arm configuration whose kinematics the scratch data holds."""
        self._qpos = as_index(self._qpos_adr)
        self._dofs = as_index(self._dof_adr)
        lo = model.jnt_range[model.dof_jntid[self._dof_adr], 0]
        hi = model.jnt_range[model.dof_jntid[self._dof_adr], 1]
        self._limits = list(zip(lo.tolist(), hi.tolist(), strict=True))
        """(lower, upper) joint limits (rad) as Python floats, for the per-solve range check."""
        self._bind_views()

    def _bind_views(self) -> None:
        """Views into the scratch data and the work arrays, made once: indexing a MuJoCo array
        costs about as much per call as the small operations of the solve themselves."""
        data, site = self._data, self._site
        self._site_xpos = data.site_xpos[site]
        self._site_xmat = data.site_xmat[site]
        self._qpos_view = data.qpos[self._qpos] if isinstance(self._qpos, slice) else None
        self._jac_pos, self._jac_rot = self._jac[:3], self._jac[3:]
        self._jac_t = self._jac.T
        dofs = self._dofs
        contiguous = isinstance(dofs, slice)
        self._jacp_arm = self._jacp[:, dofs] if contiguous else None
        self._jacr_arm = self._jacr[:, dofs] if contiguous else None

    def forward(self, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """TCP position (m) and orientation matrix at the arm configuration ``qpos``."""
        data = self._data
        data.qpos[self._qpos_adr] = qpos
        mujoco.mj_kinematics(self._model, data)
        self._kinematics_key = b""  # not a solve's configuration: the next solve recomputes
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
        model, data = self._model, self._data
        q = np.array(q_init, dtype=float)
        jac, system, step = self._jac, self._system, self._step
        site_xpos, site_xmat = self._site_xpos, self._site_xmat
        tol_pos, tol_rot = self._tolerance_m, self._rot_tolerance
        # ``tolist`` gives the same Python floats as ``float`` of each element, at an eighth of
        # the cost of iterating the array.
        target = np.asarray(target_pos, dtype=float).tolist()
        goal = tuple(np.asarray(target_quat, dtype=float).tolist())
        have_kinematics = q.tobytes() == self._kinematics_key
        site_conj = self._site_conj
        iteration = 0
        while True:
            if not have_kinematics:
                if self._qpos_view is not None:
                    self._qpos_view[:] = q
                else:
                    data.qpos[self._qpos] = q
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
            self._err[:] = err_pos + err_rot
            mujoco.mj_comPos(model, data)
            mujoco.mj_jacSite(model, data, self._jacp, self._jacr, self._site)
            if self._jacp_arm is not None:
                self._jac_pos[:] = self._jacp_arm
                self._jac_rot[:] = self._jacr_arm
            else:
                self._jac_pos[:] = self._jacp[:, self._dofs]
                self._jac_rot[:] = self._jacr[:, self._dofs]
            # dq = J^T (J J^T + lambda^2 I)^-1 e
            np.matmul(jac, self._jac_t, out=system)
            self._system_diagonal += self._damping_sq
            mujoco.mju_cholFactor(system, 0.0)
            mujoco.mju_cholSolve(step, system, self._err)
            q += self._jac_t @ step
            iteration += 1
        converged = pos_err <= tol_pos and rot_err <= tol_rot and self._within_limits(q)
        return IkResult(qpos=q, converged=converged, position_error_m=pos_err, iterations=iteration)

    def _within_limits(self, q: np.ndarray) -> bool:
        """No joint below its lower or above its upper limit (a NaN counts as within, as
        numpy's comparisons have it)."""
        for value, (lower, upper) in zip(q.tolist(), self._limits, strict=True):
            if value < lower or value > upper:
                return False
        return True


def as_index(addresses: np.ndarray) -> slice | np.ndarray:
    """A slice when the addresses are contiguous (a view, cheaper than fancy indexing)."""
    start = int(addresses[0])
    if np.array_equal(addresses, np.arange(start, start + len(addresses))):
        return slice(start, start + len(addresses))
    return addresses
