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

Where do Newton's iterations start? When the model's geometry has joint V on joint I's axis (the
fin's design), the passive joints have a closed form in Delta = theta_5 - theta_1 (see
:class:`ClosedFormStart`); it is verified against the Pinocchio residual when the closure is built
and then used as the start of every cold solve. Pinocchio's residual still decides convergence.
A model without that geometry starts from the rest pose.

Every solution is on the assembly branch (both links of positive length) with theta_2 in
(-pi, pi]. A start given by the caller (``guess``, ``warm``) that fails or lands elsewhere falls
back to the cold solve, so no start can change the answer, only the work done.

Near |Delta| = 90 deg the links stretch without bound (dz_4 = L1 / cos Delta - L5) and the loop
is ill-conditioned: Newton from different starts ends up to 6e-8 m apart (measured at dz ~ 1e3
m and more; <= 1.4e-13 m while dz <= 12 m), and from the rest pose it may not converge at all
(a fin without a closed form, from dz ~ 10 m on). Where a start's answer stretches a link to
more than :data:`STRETCH_TRUSTED` times its length, the cold solve answers instead (its values
or its :class:`ClosureError`), so there too the answer never depends on the start.

Thread safety: Pinocchio's ``Data`` and the configuration buffer are per thread, so one closure
may be used from several threads at once.
"""

from __future__ import annotations

import math
import threading
from typing import NamedTuple, Sequence

import numpy as np
import pinocchio as pin

from .description.urdf import BallConstraint
from .errors import ClosureError, DescriptionError, FinValueError

SERVOS = ("theta_1", "theta_5")
PASSIVE = ("theta_2", "dz_3", "dz_4")

_jacobians = pin.computeJointJacobians
_PI = math.pi
_TWO_PI = 2.0 * math.pi
#: Residual [m] below which a closed loop is not polished by one more Newton step.
POLISH = 1e-15
#: A link stretched beyond this many times its length (rear link L5 + dz_4, connector L2 + dz_3;
#: |Delta| > 84.3 deg on the fin) is answered by the cold solve only, whatever the start.
STRETCH_TRUSTED = 10.0
#: Newton outcomes
_OK, _OFF_BRANCH, _FAILED = 0, 1, 2


class ClosureSolution(NamedTuple):
    """Passive joints that close the loop for given servo angles."""

    theta_2: float  # [rad], connector pivot (joint II), in (-pi, pi]; equals the pitch beta
    dz_3: float  # [m], connector extension (joint III)
    dz_4: float  # [m], rear link extension (joint IV)
    residual: float  # [m], |r_n - r_m| at the solution
    iterations: int  # Newton-Raphson steps taken


def wrap_angle(x: float) -> float:
    """``x`` [rad] in (-pi, pi] (exact: IEEE remainder)."""
    if -_PI < x <= _PI:
        return x
    y = math.remainder(x, _TWO_PI)
    return _PI if y <= -_PI else y


class ClosedFormStart(NamedTuple):
    """The passive joints in closed form, for a fin whose joint V lies on joint I's axis.

    With Delta = theta_5 - theta_1, joint V ``l0`` behind joint I, the lateral link ``L1``, the
    connector ``L2`` and the rear link ``L5`` (all read from the model):

    .. math::  \\theta_2 = s \\operatorname{atan2}(L_1 \\tan\\Delta, l_0), \\quad
               d_{z3} = \\sqrt{l_0^2 + L_1^2 \\tan^2\\Delta} - L_2, \\quad
               d_{z4} = L_1 / \\cos\\Delta - L_5

    ``sign`` (s) is the one for which the Pinocchio residual vanished when the closure was built.
    Used only as Newton's start.
    """

    l0: float  # [m]
    L1: float  # [m]
    L2: float  # [m]
    L5: float  # [m]
    sign: float

    def __call__(self, theta_1: float, theta_5: float) -> tuple[float, float, float] | None:
        d = theta_5 - theta_1
        c = math.cos(d)
        if not c > 1e-9:
            return None  # |Delta| >= 90 deg: no closed loop
        w = self.L1 * math.tan(d)
        return (self.sign * math.atan2(w, self.l0), math.sqrt(self.l0 * self.l0 + w * w) - self.L2,
                self.L1 / c - self.L5)

    def arrays(self, theta_1: np.ndarray, theta_5: np.ndarray):
        """The same for arrays [rad]; ``valid`` marks where it exists (cos Delta > 1e-9)."""
        d = theta_5 - theta_1
        c = np.cos(d)
        valid = c > 1e-9
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            w = self.L1 * np.tan(d)
            x = np.stack([self.sign * np.arctan2(w, self.l0),
                          np.sqrt(self.l0 * self.l0 + w * w) - self.L2, self.L1 / c - self.L5], 1)
        x[~valid] = 0.0
        return x, valid


def start_values(name: str, value: object) -> tuple[float, float, float]:
    """``value`` as (theta_2 [rad], dz_3 [m], dz_4 [m]): three finite real numbers, theta_2
    wrapped to (-pi, pi]; anything else raises :class:`FinValueError` naming ``name``."""
    if type(value) is tuple and len(value) == 3:
        a, b, c = value
        if type(a) is float and type(b) is float and type(c) is float and \
                math.isfinite(a + b + c):
            return wrap_angle(a), b, c
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise FinValueError(f"{name} must be three real numbers (theta_2 [rad], dz_3 [m], "
                            f"dz_4 [m]); got {type(value).__name__}: {value!r}") from None
    if arr.shape != (3,):
        raise FinValueError(f"{name} must be three real numbers (theta_2 [rad], dz_3 [m], "
                            f"dz_4 [m]); got shape {arr.shape}: {value!r}")
    if isinstance(value, (str, bytes)) or any(isinstance(v, (bool, np.bool_)) for v in value):
        raise FinValueError(f"{name} must be three real numbers, got {value!r}")
    if not np.all(np.isfinite(arr)):
        raise FinValueError(f"{name} = {value!r} is not finite: theta_2 [rad], dz_3 [m] and "
                            f"dz_4 [m] must be finite numbers")
    return wrap_angle(float(arr[0])), float(arr[1]), float(arr[2])


def _cross_norm(a: np.ndarray, b: np.ndarray) -> float:
    """|a x b| of two 3-vectors (np.cross's result, without its overhead)."""
    (ax, ay, az), (bx, by, bz) = a.tolist(), b.tolist()
    return math.sqrt((ay * bz - az * by) ** 2 + (az * bx - ax * bz) ** 2
                     + (ax * by - ay * bx) ** 2)


class LoopClosure:
    """Newton-Raphson on the passive joints of the fin's closed loop.

    Args:
        open_model: the fin's open tree, built *without* mimic joints.
        ball: the ball joint read from the URDF.
        prefix: the fin's joint-name prefix.
        tol: residual at which the loop counts as closed [m].
        max_iterations: Newton steps before :class:`ClosureError`.
        checks: servo pairs (up to 15, spread over |Delta| <= 75 deg) at which the closed form
            must close the loop before it is used (a fin built from parameters has the xacro's
            geometry, for which it does: fewer suffice).

    Attributes:
        predictor: the :class:`ClosedFormStart` of this geometry, or None (rest-pose starts).
    """

    def __init__(self, open_model: pin.Model, ball: BallConstraint, prefix: str = "",
                 tol: float = 1e-12, max_iterations: int = 30, checks: int = 15):
        self.tol = tol
        self._checks = checks
        self.max_iterations = max_iterations
        self.ball = ball
        self.prefix = prefix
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

        placements = []
        for frame, body, anchor in ((ball.frame_m, ball.body_a, ball.p_ap),
                                    (ball.frame_n, ball.body_b, ball.p_bq)):
            for n in (frame, body):
                if not model.existFrame(n):
                    raise DescriptionError(f"the fin URDF has no frame {n!r}")
            f = model.frames[model.getFrameId(frame)]
            b = model.frames[model.getFrameId(body)]
            if f.parentJoint != b.parentJoint or np.any(  # np.allclose's test, without its overhead
                    np.abs(f.placement.translation - (at := b.placement.act(anchor)))
                    > 1e-9 + 1e-5 * np.abs(at)):
                raise DescriptionError(
                    f"frame {frame!r} is not at the ball constraint's anchor {anchor} on {body!r}")
            placements.append((f.parentJoint, f.placement))
        (jm, pm), (jn, pn) = placements
        # joint1 = rear link (m), joint2 = connector (n): the error is R_m^T (r_n - r_m)
        self.constraint = pin.PointAnchorConstraintModel(model, jm, pm, jn, pn)
        self._tls = threading.local()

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
        # lengths of the links in the loop, for the assembly-branch check
        self.connector_length = float(np.linalg.norm(pn.translation))
        self.rear_length = float(np.linalg.norm(pm.translation))
        self.predictor = self._find_predictor()
        self.spin_axis_m = self._find_spin_axis()

    @property
    def predictor(self) -> ClosedFormStart | None:
        """The :class:`ClosedFormStart` of this geometry, or None (cold solves start at rest)."""
        return self._predictor

    @predictor.setter
    def predictor(self, value: ClosedFormStart | None) -> None:
        self._predictor = value
        self._fast = None if value is None else (
            value.l0, value.L1, value.L2, value.L5, value.sign, *self._iq_servo, *self._iq_pas,
            self.rear_length, self.connector_length)

    def _find_spin_axis(self) -> tuple[float, float, float] | None:
        """The rear link's spin axis in frame ball_m, if constant there (it is when ball_m sits
        on the spinning link): the ball tilt then needs only the rotation from m to n."""
        if self._iv_spin is None:
            return None
        model, (data, cd, _) = self.model, self._work()  # this thread's buffers, made once
        cm = self.constraint
        axes = []
        for vals in ((0.0, 0.0, 0.0, 0.0, 0.0, 0.0), (0.3, -0.5, 0.4, 0.01, 0.02, 0.7)):
            q = self.loop_q(*vals)
            pin.computeJointJacobians(model, data, q)
            cm.calc(model, data, cd)
            s = np.array(data.J[3:6, self._iv_spin])
            axes.append(cd.oMc1.rotation.T @ (s / np.linalg.norm(s)))
        if np.abs(axes[0] - axes[1]).max() > 1e-12:
            return None
        return tuple(float(a) for a in axes[0])

    # -- per-thread buffers ----------------------------------------------------------------------
    def _work(self):
        """This thread's (Pinocchio Data, constraint data, q buffer)."""
        try:
            return self._tls.work
        except AttributeError:
            w = (self.model.createData(), self.constraint.createData(), pin.neutral(self.model))
            self._tls.work = w
            return w

    @property
    def data(self) -> pin.Data:
        """The calling thread's Pinocchio data (it holds that thread's last solve)."""
        return self._work()[0]

    @property
    def constraint_data(self):
        """The calling thread's constraint data (it holds that thread's last solve)."""
        return self._work()[1]

    @property
    def q(self) -> np.ndarray:
        """The calling thread's loop configuration buffer."""
        return self._work()[2]

    # -- the geometry's closed form ----------------------------------------------------------------
    def _find_predictor(self) -> ClosedFormStart | None:
        """The closed-form start, if joint V lies on joint I's axis and the formula closes the
        loop (Pinocchio residual <= 1e-11 m) at test servo pairs; else None."""
        model = self.model
        data, cd, _ = self._work()  # this thread's buffers, made once
        q0 = pin.neutral(model)
        pin.computeJointJacobians(model, data, q0)
        p = self.prefix
        j1, j5, j2 = (model.getJointId(p + n) for n in ("theta_1", "theta_5", "theta_2"))
        v1, v5 = (model.idx_vs[j] for j in (j1, j5))
        J = data.J  # (a copy of the whole Jacobian: read once)
        a1 = np.array(J[3:6, v1])
        a5 = np.array(J[3:6, v5])
        if np.linalg.norm(a1) < 1e-12 or np.linalg.norm(a5) < 1e-12:
            return None  # not revolute
        a1 = a1 / np.linalg.norm(a1)
        a5 = a5 / np.linalg.norm(a5)
        p1, p5, p2 = (np.array(data.oMi[j].translation) for j in (j1, j5, j2))
        if _cross_norm(a1, a5) > 1e-9 or _cross_norm(p5 - p1, a1) > 1e-9:
            return None  # joint V is not on joint I's axis
        l0 = float(np.linalg.norm(p5 - p1))
        r = p2 - p1
        L1 = float(np.linalg.norm(r - (r @ a1) * a1))
        if l0 < 1e-9 or L1 < 1e-9:
            return None
        cm = self.constraint
        pairs = [(t1, t1 + d) for t1 in (-0.9, 0.0, 0.6) for d in (-1.3, -0.5, 0.0, 0.4, 1.2)]
        pairs = pairs[::max(1, len(pairs) // max(1, self._checks))]
        for sign in (1.0, -1.0):
            cand = ClosedFormStart(l0, L1, self.connector_length, self.rear_length, sign)
            worst = 0.0
            for t1, t5 in pairs:
                q = self.loop_q(t1, t5, *cand(t1, t5))
                pin.forwardKinematics(model, data, q)
                cm.calc(model, data, cd)
                worst = max(worst, float(np.linalg.norm(cd.constraint_position_error)))
            if worst <= 1e-11:
                return cand
        return None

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
        data, cdata, _ = self._work()
        pin.forwardKinematics(self.model, data, q)
        self.constraint.calc(self.model, data, cdata)
        return cdata.constraint_position_error.copy()

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """d Phi / d q, shape (3, nv) over the loop model's velocity (eq. 11)."""
        data, cdata, _ = self._work()
        pin.computeJointJacobians(self.model, data, q)
        self.constraint.calc(self.model, data, cdata)
        return self.constraint.jacobian(self.model, data, cdata).copy()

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
              guess: Sequence[float] | None = None, *,
              warm: Sequence[float] | None = None) -> ClosureSolution:
        """Close the loop for servo angles ``theta_1``, ``theta_5`` [rad].

        Cold (no ``guess``): Newton starts from the closed form (:attr:`predictor`) where the
        geometry has one, then, if that fails, from the rest pose. ``guess`` = (theta_2 [rad],
        dz_3 [m], dz_4 [m]) starts it there instead; ``warm`` (a nearby solution, same layout)
        is used as the start only when there is no closed form. A start that does not converge,
        or converges off the assembly branch, falls back to the cold solve; a malformed one
        (NaN, wrong shape or type) raises :class:`FinValueError`. Raises :class:`ClosureError`
        unless the residual reaches ``tol`` on the assembly branch (links not folded through
        their pivots). theta_2 is returned in (-pi, pi].
        """
        fast = self._fast
        if guess is None and fast is not None:
            # the cold solve from the closed form, its first evaluation inlined: the same
            # arithmetic and decisions as _newton from that start (the common case: closed)
            d = theta_5 - theta_1
            c = math.cos(d)
            if c > 1e-9:
                l0, L1, L2, L5, sign, i1, i5, i2, i3, i4, lm, ln = fast
                v = L1 * math.tan(d)
                t2 = sign * math.atan2(v, l0)
                d3 = math.sqrt(l0 * l0 + v * v) - L2
                d4 = L1 / c - L5
                try:
                    data, cdata, q = self._tls.work
                except AttributeError:
                    data, cdata, q = self._work()
                q[i1] = theta_1
                q[i5] = theta_5
                q[i2] = t2
                q[i3] = d3
                q[i4] = d4
                _jacobians(self.model, data, q)
                self.constraint.calc(self.model, data, cdata)
                ex, ey, ez = cdata.constraint_position_error.tolist()
                r = math.sqrt(ex * ex + ey * ey + ez * ez)
                if r <= self.tol and r <= POLISH and ln + d3 > 0.0 and lm + d4 > 0.0:
                    return ClosureSolution(t2, d3, d4, r, 0)
        w = self._work()
        if guess is None and warm is not None and self.predictor is None:
            guess = start_values("warm", warm)
        elif guess is not None:
            guess = start_values("guess", guess)
        if guess is not None:
            out = self._newton(w, theta_1, theta_5, *guess)
            if out[5] == _OK and self.trusted(out[1], out[2]):
                return ClosureSolution(wrap_angle(out[0]), out[1], out[2], out[3], out[4])
        return self._cold(w, theta_1, theta_5)

    def trusted(self, dz_3, dz_4):
        """Whether a start's answer (dz_3, dz_4 [m], floats or arrays) may stand: neither link
        stretched beyond :data:`STRETCH_TRUSTED` times its length (else the cold solve
        answers)."""
        ln, lm = self.connector_length, self.rear_length
        return (ln + dz_3 <= STRETCH_TRUSTED * ln) & (lm + dz_4 <= STRETCH_TRUSTED * lm)

    def _cold(self, w, theta_1: float, theta_5: float) -> ClosureSolution:
        start = self.predictor(theta_1, theta_5) if self.predictor is not None else None
        if start is not None:
            out = self._newton(w, theta_1, theta_5, *start)
            if out[5] == _OK:
                return ClosureSolution(wrap_angle(out[0]), out[1], out[2], out[3], out[4])
        out = self._newton(w, theta_1, theta_5, 0.0, 0.0, 0.0)
        t2, d3, d4, r, it, status = out
        if status == _OK:
            return ClosureSolution(wrap_angle(t2), d3, d4, r, it)
        if status == _OFF_BRANCH:
            raise ClosureError(
                f"closure converged off the assembly branch (dz_3 = {d3:.6g} m, "
                f"dz_4 = {d4:.6g} m) for theta_1 = {theta_1:.6g} rad, "
                f"theta_5 = {theta_5:.6g} rad", residual=r, iterations=it)
        raise ClosureError(
            f"loop closure did not converge for theta_1 = {theta_1:.6g} rad, theta_5 = "
            f"{theta_5:.6g} rad: residual {r:.3g} m after {it} iterations (tol {self.tol:g} m)",
            residual=r, iterations=it)

    def _newton(self, w, theta_1: float, theta_5: float, t2: float, d3: float, d4: float):
        """Damped Newton from (t2, d3, d4): (theta_2, dz_3, dz_4, residual, iterations, status)."""
        model = self.model
        data, cdata, q = w
        i1, i5 = self._iq_servo
        i2, i3, i4 = self._iq_pas
        c2, c3, c4 = self._iv_pas
        q[i1] = theta_1
        q[i5] = theta_5
        if self._iq_spin is not None:
            q[self._iq_spin] = 0.0
        cmodel = self.constraint
        jacobians = pin.computeJointJacobians
        calc = cmodel.calc
        tol = self.tol
        max_it = self.max_iterations
        r = r_prev = math.inf
        b2, b3, b4 = t2, d3, d4  # the last accepted iterate
        s2 = s3 = s4 = 0.0  # its Newton step
        scale = 1.0
        it = 0
        polished = False
        for _ in range(4 * max_it + 1):
            q[i2] = t2
            q[i3] = d3
            q[i4] = d4
            jacobians(model, data, q)
            calc(model, data, cdata)
            ex, ey, ez = cdata.constraint_position_error.tolist()
            r = math.sqrt(ex * ex + ey * ey + ez * ez)
            if r <= tol:
                if r <= POLISH or polished or it == max_it:
                    if self.connector_length + d3 <= 0.0 or self.rear_length + d4 <= 0.0:
                        return t2, d3, d4, r, it, _OFF_BRANCH
                    return t2, d3, d4, r, it, _OK
                # closed, but not to rounding: one more step, so that any start gives the same
                # values to ~1e-15 (a residual of 1e-12 m can leave theta_2 1e-12 rad off)
                polished = True
            elif not r < r_prev:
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
            j0, j1, j2 = cmodel.jacobian(model, data, cdata).tolist()
            step = _cofactor_solve(j0[c2], j0[c3], j0[c4], j1[c2], j1[c3], j1[c4],
                                   j2[c2], j2[c3], j2[c4], -ex, -ey, -ez)
            if step is None:
                break
            s2, s3, s4 = step
            t2 += s2
            d3 += s3
            d4 += s4
        return t2, d3, d4, r, it, _FAILED


def _cofactor_solve(a, b, c, d, e, f, g, h, k, x, y, z):
    """Solve [[a b c] [d e f] [g h k]] s = (x, y, z) by cofactors (Python floats: cheaper than
    numpy at this size); None when singular."""
    A, B, C = e * k - f * h, f * g - d * k, d * h - e * g
    det = a * A + b * B + c * C
    if det == 0.0 or not math.isfinite(det):
        return None
    inv = 1.0 / det
    return ((A * x + (c * h - b * k) * y + (b * f - c * e) * z) * inv,
            (B * x + (a * k - c * g) * y + (c * d - a * f) * z) * inv,
            (C * x + (b * g - a * h) * y + (a * e - b * d) * z) * inv)
