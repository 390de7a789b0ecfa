"""The swimming body's motion again, with MuJoCo's multibody instead of Pinocchio's.

The shipped ``mjcf/manta.xml`` (generated from the same xacro as the URDF) gets a free joint on
``base_link`` and no gravity. At every evaluation of the integrator the fins' joints take their
prescribed values, rates and accelerations, and MuJoCo gives the whole robot's mass matrix and
bias forces (``mj_forward``, ``mj_fullM``: its own composite-rigid-body and recursive
Newton-Euler, from the MJCF's bodies and inertias). The same water, hull and buoyancy wrenches
as :class:`Swimmer`'s (one :class:`FinWater` call) are applied in MuJoCo's coordinates: the free
joint's qvel is (the origin's velocity in the world, the angular velocity in body axes), so with
R the body's orientation, T = diag(R, I) and c = (R (Ω × V), 0),

.. math::  (Tᵀ M_{bb} T + M_A + M_{A,fins})\\,ν̇ = W - Tᵀ (M_{bb} c + M_{bj} q̈_j + b_b)

(b the bias forces), integrated by the same fixed-step scheme. Only the body's motion comes from
MuJoCo; the recorded torques and powers are Pinocchio's.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .hull import _cross3
from .swimmer import Swimmer


def floating_mjcf(path=None):
    """The manta's MuJoCo model with a free joint ``base`` on ``base_link``, gravity off."""
    import mujoco
    from ..paths import MANTA_MJCF_PATH
    spec = mujoco.MjSpec.from_file(str(path or MANTA_MJCF_PATH))
    spec.body("base_link").add_freejoint(name="base")
    model = spec.compile()
    model.opt.gravity[:] = 0.0
    return model


class MujocoSwimmer(Swimmer):
    """A :class:`Swimmer` whose body accelerations are MuJoCo's (see the module's text)."""

    def __init__(self, *args, mjcf=None, **kwargs):
        import mujoco
        super().__init__(*args, **kwargs)
        self._mj = mujoco
        self.mj_model = floating_mjcf(mjcf)
        self.mj_data = mujoco.MjData(self.mj_model)
        m, mm = self.model, self.mj_model
        self._map = []  # (pinocchio idx_q, idx_v, mujoco qposadr, dofadr)
        for j in range(1, m.njoints):
            jid = mujoco.mj_name2id(mm, mujoco.mjtObj.mjOBJ_JOINT, m.names[j])
            if jid < 0:
                raise KeyError(m.names[j])  # pragma: no cover
            self._map.append((m.joints[j].idx_q, m.joints[j].idx_v,
                              int(mm.jnt_qposadr[jid]), int(mm.jnt_dofadr[jid])))
        self._M = np.zeros((mm.nv, mm.nv))

    def _evaluate(self, pose, nu, qf, vf, af, S, rates, record=True):
        nd_pin, out = super()._evaluate(pose, nu, qf, vf, af, S, rates, record)
        mj, mm, d = self._mj, self.mj_model, self.mj_data
        R = pose.rotation
        V, W = nu[:3], nu[3:]
        x = pin.SE3ToXYZQUAT(pose)
        d.qpos[:] = 0.0
        d.qpos[:3] = x[:3]
        d.qpos[3:7] = [x[6], x[3], x[4], x[5]]
        d.qvel[:] = 0.0
        d.qvel[:3] = R @ V
        d.qvel[3:6] = W
        aj = np.zeros(mm.nv)
        for iq, iv, qa, da in self._map:
            d.qpos[qa] = qf[iq]
            d.qvel[da] = vf[iv]
            aj[da] = af[iv]
        mj.mj_forward(mm, d)
        mj.mj_fullM(mm, d, self._M)
        M = self._M
        T = np.zeros((6, 6))
        T[:3, :3] = R
        T[3:, 3:] = np.eye(3)
        c = np.concatenate([R @ _cross3(W, V), np.zeros(3)])
        rest = M[:6, :6] @ c + M[:6, 6:] @ aj[6:] + d.qfrc_bias[:6]
        # the same wrenches as Pinocchio's path, at ν̇ = 0, and their added masses
        loads = self.water.loads(qf, vf, af, nu, np.zeros(6))
        hull = self.hull
        F = hull.drag(nu) - hull.added_mass_coriolis(nu) + hull.gravity_wrench(R)
        A = T.T @ M[:6, :6] @ T + hull.added_mass_matrix
        for L in loads.values():
            F = F + L.wrench
            A = A + L.added_mass
        nd = np.linalg.solve(A, F - T.T @ rest)
        return nd, (dict(out, mujoco_minus_pinocchio=nd - nd_pin) if record else None)
