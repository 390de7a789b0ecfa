"""The loop closure: the ball joint m = n as a Pinocchio constraint, solved by Newton-Raphson.

The paper (§2.1) cuts the closed chain at the spherical joint and asks the two open chains to meet:

.. math::  \\Phi(\\theta_{act}, \\theta_{pas}) = R_m^T (r_n - r_m) = 0          (eq. 10)

with the servos held (:math:`\\Delta\\theta_{act} = 0`) it solves

.. math::  \\Phi_{\\theta pas} \\, \\Delta\\theta_{pas} = -\\Phi                  (eq. 16)

for the passive joints :math:`\\theta_{pas} = (\\theta_2, d_{z3}, d_{z4})` (eq. 2, reordered).
Here :math:`\\Phi` and its Jacobian come from Pinocchio's ``PointAnchorConstraintModel`` between the
frames ``ball_m`` (rear link) and ``ball_n`` (connector), read from the URDF's
``<drake:ball_constraint>``. The constraint lives on the loop's own model: the open tree without
mimic joints, with the compliant joint (which is not in the loop) locked; Pinocchio 4.1's
constraint Jacobians are wrong on models with mimic joints.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from .description.urdf import BallConstraint
from .errors import ClosureError, DescriptionError

SERVOS = ("theta_1", "theta_5")
PASSIVE = ("theta_2", "dz_3", "dz_4")


class ClosureSolution(NamedTuple):
    """Passive joints that close the loop for given servo angles."""

    theta_2: float  # [rad], connector pivot (joint II); equals the pitch beta
    dz_3: float  # [m], connector extension (joint III)
    dz_4: float  # [m], rear link extension (joint IV)
    residual: float  # [m], |r_n - r_m| at the solution
    iterations: int  # Newton-Raphson steps taken


class LoopClosure:
    """Newton-Raphson on the passive joints of the fin's closed loop.

    Args:
        open_model: the fin's open tree, built *without* mimic joints.
        ball: the ball joint read from the URDF.
        prefix: the fin's joint-name prefix.
        tol: residual at which the loop counts as closed [m].
        max_iterations: Newton steps before :class:`ClosureError`.
    """

    def __init__(self, open_model: pin.Model, ball: BallConstraint, prefix: str = "",
                 tol: float = 1e-12, max_iterations: int = 30):
        self.tol = tol
        self.max_iterations = max_iterations
        self.ball = ball
        names = [prefix + n for n in (*SERVOS, *PASSIVE)]
        if ball.spin_joint:
            names.append(ball.spin_joint)
        for n in names:
            if not open_model.existJointName(n):
                raise DescriptionError(f"the fin URDF has no joint {n!r}")
        keep = {open_model.getJointId(n) for n in names}
        lock = [j for j in range(1, open_model.njoints) if j not in keep]
        model = pin.buildReducedModel(open_model, lock, pin.neutral(open_model)) if lock \
            else open_model
        self.model = model
        self.data = model.createData()

        placements = []
        for frame, body, anchor in ((ball.frame_m, ball.body_a, ball.p_ap),
                                    (ball.frame_n, ball.body_b, ball.p_bq)):
            for n in (frame, body):
                if not model.existFrame(n):
                    raise DescriptionError(f"the fin URDF has no frame {n!r}")
            f = model.frames[model.getFrameId(frame)]
            b = model.frames[model.getFrameId(body)]
            if f.parentJoint != b.parentJoint or not np.allclose(
                    f.placement.translation, b.placement.act(anchor), atol=1e-9):
                raise DescriptionError(
                    f"frame {frame!r} is not at the ball constraint's anchor {anchor} on {body!r}")
            placements.append((f.parentJoint, f.placement))
        (jm, pm), (jn, pn) = placements
        # joint1 = rear link (m), joint2 = connector (n): the error is R_m^T (r_n - r_m)
        self.constraint = pin.PointAnchorConstraintModel(model, jm, pm, jn, pn)
        self.constraint_data = self.constraint.createData()

        def iq(n: str) -> int:
            return model.idx_qs[model.getJointId(n)]

        def iv(n: str) -> int:
            return model.idx_vs[model.getJointId(n)]

        self._iq_servo = tuple(iq(prefix + n) for n in SERVOS)
        self._iq_pas = tuple(iq(prefix + n) for n in PASSIVE)
        self._iv_pas = tuple(iv(prefix + n) for n in PASSIVE)
        self._iv_servo = tuple(iv(prefix + n) for n in SERVOS)
        self._iq_spin = iq(ball.spin_joint) if ball.spin_joint else None
        self._iv_spin = iv(ball.spin_joint) if ball.spin_joint else None
        self.q = pin.neutral(model)
        # lengths of the links in the loop, for the assembly-branch check
        self.connector_length = float(np.linalg.norm(pn.translation))
        self.rear_length = float(np.linalg.norm(pm.translation))

    # -- the constraint and its Jacobian -------------------------------------------------------
    def loop_q(self, theta_1: float, theta_5: float, theta_2: float, dz_3: float, dz_4: float,
               spin: float = 0.0) -> np.ndarray:
        """Configuration of the loop model for the given joint values (SI)."""
        q = pin.neutral(self.model)
        for i, v in zip((*self._iq_servo, *self._iq_pas), (theta_1, theta_5, theta_2, dz_3, dz_4)):
            q[i] = v
        if self._iq_spin is not None:
            q[self._iq_spin] = spin
        return q

    def residual(self, q: np.ndarray) -> np.ndarray:
        """Phi = R_m^T (r_n - r_m) [m], expressed in the frame ball_m (eq. 10)."""
        pin.forwardKinematics(self.model, self.data, q)
        self.constraint.calc(self.model, self.data, self.constraint_data)
        return self.constraint_data.constraint_position_error.copy()

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """d Phi / d q, shape (3, nv) over the loop model's velocity (eq. 11)."""
        pin.computeJointJacobians(self.model, self.data, q)
        self.constraint.calc(self.model, self.data, self.constraint_data)
        return self.constraint.jacobian(self.model, self.data, self.constraint_data).copy()

    @property
    def passive_velocity_indices(self) -> tuple[int, int, int]:
        """Columns of :meth:`jacobian` for (theta_2, dz_3, dz_4) (eq. 14)."""
        return self._iv_pas

    @property
    def servo_velocity_indices(self) -> tuple[int, int]:
        """Columns of :meth:`jacobian` for (theta_1, theta_5) (eq. 13)."""
        return self._iv_servo

    # -- Newton-Raphson (eq. 16) ---------------------------------------------------------------
    def solve(self, theta_1: float, theta_5: float,
              guess: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> ClosureSolution:
        """Close the loop for servo angles ``theta_1``, ``theta_5`` [rad].

        ``guess`` = (theta_2 [rad], dz_3 [m], dz_4 [m]) starts the iteration: the rest pose for a
        cold solve, the previous sample's solution for a warm one. Raises :class:`ClosureError`
        unless the residual reaches ``tol`` on the assembly branch (links not folded through
        their pivots).
        """
        model, data, cmodel, cdata = self.model, self.data, self.constraint, self.constraint_data
        q = self.q
        i1, i5 = self._iq_servo
        i2, i3, i4 = self._iq_pas
        c2, c3, c4 = self._iv_pas
        q[i1] = theta_1
        q[i5] = theta_5
        if self._iq_spin is not None:
            q[self._iq_spin] = 0.0
        t2, d3, d4 = guess
        jacobians = pin.computeJointJacobians
        calc = cmodel.calc
        jac = cmodel.jacobian
        sqrt = math.sqrt
        tol = self.tol
        max_it = self.max_iterations
        r = r_prev = math.inf
        b2, b3, b4 = t2, d3, d4  # the last accepted iterate
        s2 = s3 = s4 = 0.0  # its Newton step
        scale = 1.0
        it = 0
        for _ in range(4 * max_it):
            q[i2] = t2
            q[i3] = d3
            q[i4] = d4
            jacobians(model, data, q)
            calc(model, data, cdata)
            ex, ey, ez = cdata.constraint_position_error.tolist()
            r = sqrt(ex * ex + ey * ey + ez * ez)
            if r <= tol:
                if self.connector_length + d3 <= 0.0 or self.rear_length + d4 <= 0.0:
                    raise ClosureError(
                        f"closure converged off the assembly branch (dz_3 = {d3:.6g} m, "
                        f"dz_4 = {d4:.6g} m) for theta_1 = {theta_1:.6g} rad, "
                        f"theta_5 = {theta_5:.6g} rad", residual=r, iterations=it)
                return ClosureSolution(t2, d3, d4, r, it)
            if not r < r_prev:
                # damped Newton: the full step did not reduce |Phi|, so halve it from the last
                # accepted iterate
                scale *= 0.5
                if scale < 1e-6:
                    break
                t2 = b2 + scale * s2
                d3 = b3 + scale * s3
                d4 = b4 + scale * s4
                continue
            if it == max_it:
                break
            it += 1
            r_prev = r
            b2, b3, b4 = t2, d3, d4
            scale = 1.0
            j0, j1, j2 = jac(model, data, cdata).tolist()
            a, b, c = j0[c2], j0[c3], j0[c4]
            d, e, f = j1[c2], j1[c3], j1[c4]
            g, h, k = j2[c2], j2[c3], j2[c4]
            # 3x3 solve of J_pas * step = -Phi by cofactors (numpy costs more than Pinocchio here)
            A, B, C = e * k - f * h, f * g - d * k, d * h - e * g
            det = a * A + b * B + c * C
            if det == 0.0 or not math.isfinite(det):
                break
            inv = -1.0 / det
            s2 = (A * ex + (c * h - b * k) * ey + (b * f - c * e) * ez) * inv
            s3 = (B * ex + (a * k - c * g) * ey + (c * d - a * f) * ez) * inv
            s4 = (C * ex + (b * g - a * h) * ey + (a * e - b * d) * ez) * inv
            t2 += s2
            d3 += s3
            d4 += s4
        raise ClosureError(
            f"loop closure did not converge for theta_1 = {theta_1:.6g} rad, theta_5 = "
            f"{theta_5:.6g} rad: residual {r:.3g} m after {it} iterations (tol {self.tol:g} m)",
            residual=r, iterations=it)
