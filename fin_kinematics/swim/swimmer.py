"""The free-swimming manta: the body's 6-DoF motion under both fins' prescribed gaits.

The approach: the fins' joints follow their closed-loop solutions of the servo angles
(:func:`~fin_kinematics.swim.gait.prescribe`), prescribed kinematically; the body's motion is
integrated from the Newton-Euler equations of the whole multibody on a floating base. With
Pinocchio on the free-flyer model (``urdf/manta.urdf`` with a ``JointModelFreeFlyer`` root, no
mimic joints, the rear links' spins locked), q = (body pose, fins' joints), v = (ν, q̇_j):

.. math::  (M_{bb} + M_A + M_{A,fins})\\,ν̇ = -(M_{bj} q̈_j + h_b)
           + W_{fins} - C_A(ν)ν + D(ν) + G(R)

with M from CRBA, M_bj q̈_j + h_b the body rows of RNEA at (q, v, (0, q̈_j)), W_fins the water's
wrench from the fins (:class:`~fin_kinematics.swim.water.FinWater`, at ν̇ = 0, its added mass
M_A,fins taken implicitly), and the hull's added mass M_A, its Kirchhoff terms C_A, drag D and
weight and buoyancy G (:class:`~fin_kinematics.swim.hull.Hull`). The joints' rows then give what
the servos apply: τ_j = M_jb ν̇ + M_jj q̈_j + h_j − Q_w,j − τ_s, and per fin τ_y = Sᵀ τ_j (the loop's
reaction drops out, J S = 0), τ_y = (Q_θ1, Q_θ5, Q_Ψ).

Integration: a fixed step h (about 1/500 s, whole periods in whole steps, see
:mod:`~fin_kinematics.swim.gait`) by Heun's method (explicit trapezoid, second order; the
fins' motion is known at both ends of every step), or ``"euler"``: semi-implicit Euler (ν first,
then the pose with the new ν), first order. The pose is updated on SE(3): M ← M exp(h ν).

Energy (checked by the tests): the servos' work equals the change of the kinetic energy (the
multibody's ½ vᵀ M v and the hull's water ½ νᵀ M_A ν), of the buoyancy's and the sheet's
potential, plus the work done on the water by the fins and the hull's drag.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from ..errors import FinValueError
from ..validation import positive_number
from .gait import Gait, PrescribedFins, prescribe
from .hull import Hull
from .water import SIDES, FinWater

INTEGRATORS = ("heun", "euler")
#: Default rate of the fixed step [Hz].
RATE = 500.0


@dataclass(frozen=True)
class SwimRun:
    """A run, one row per step (SI; world frame z up unless said; body axes = base_link's).

    Attributes:
        t (N,); position (N, 3); orientation (N, 4) quaternion (x, y, z, w), body to world;
        rpy (N, 3) roll, pitch, yaw [rad] (yaw unwrapped); velocity (N, 6) ν = (V, Ω) in body
        axes; world_velocity (N, 3); acceleration (N, 6) ν̇;
        tau: {side: (N, 3)} τ_y [N m]; rates: {side: (N, 3)} ẏ [rad/s];
        servo_power (N,) Σ τ_y · ẏ [W]; water_power (N,) the fins' water's power (negative:
        work on the water); drag_power (N,) the hull drag's; fin_wrench: {side: (N, 6)} body axes;
        kinetic (N,) the multibody's and the hull's added mass's kinetic energy [J]; potential
        (N,) buoyancy's and the sheet's [J]; fins_force (N, 3) the water's force on both fins
        [N], drag_force (N, 3) the hull's drag [N], world frame;
        fins: the :class:`PrescribedFins`; gait; hull; mass: the robot's total [kg].
    """

    t: np.ndarray
    position: np.ndarray
    orientation: np.ndarray
    rpy: np.ndarray
    velocity: np.ndarray
    world_velocity: np.ndarray
    acceleration: np.ndarray
    tau: dict
    rates: dict
    servo_power: np.ndarray
    water_power: np.ndarray
    drag_power: np.ndarray
    fin_wrench: dict
    kinetic: np.ndarray
    potential: np.ndarray
    fins_force: np.ndarray
    drag_force: np.ndarray
    fins: PrescribedFins = field(repr=False)
    gait: Gait = field(repr=False)
    hull: Hull = field(repr=False)
    mass: float = 0.0
    integrator: str = "heun"

    @property
    def step(self) -> float:
        return self.fins.step


class Swimmer:
    """The manta robot free in the water (see the module's text).

    Args:
        robot: the :class:`~fin_kinematics.robot.Robot` (default: the packaged manta).
        water: a :class:`FinWater` for the fins (default: the blade-element :class:`~.blade_water.BladeWater` of ``robot``; :class:`~.water.StripWater` the normal-force one).
        hull: the hull (default: from the robot's design parameters, or the packaged ones, in
            the fins' water's density).
        compliant: the sheet and its wire (:class:`CompliantJoint`; default: those parameters').
    """

    def __init__(self, robot=None, water: FinWater | None = None, hull: Hull | None = None,
                 compliant=None):
        from ..compliant import CompliantJoint
        from ..description.parameters import default_parameters
        from ..robot import load_robot
        self.robot = robot or load_robot()
        if water is None:
            from .blade_water import BladeWater
            water = BladeWater(self.robot)
        self.water = water
        params = getattr(self.robot, "params", None) or default_parameters()
        density = getattr(getattr(self.water, "water", None), "density", None)
        self.hull = hull or Hull.from_parameters(params, **({"density": density}
                                                             if density else {}))
        self.model, self.floating = self.robot.swimming_models()
        if self.model.nv != self.water.model.nv:
            raise FinValueError("the water model's joints are not the robot's")
        self.data = self.floating.createData()
        self.mass = float(sum(i.mass for i in self.floating.inertias))
        # the sheet's springs on the compliant joints (−k ψ_i)
        k = (compliant or CompliantJoint.from_parameters(params)).joint_stiffness
        self.spring = np.zeros(self.model.nv)
        self._spring_q = []
        for fin in self.robot.fins.values():
            for c in ("psi_1", "psi_2", "psi_3"):
                j = self.model.joints[self.model.getJointId(fin.prefix + c)]
                self.spring[j.idx_v] = k
                self._spring_q.append((j.idx_q, j.idx_v))
        self._spring_iq = np.array([iq for iq, _ in self._spring_q])
        self._spring_iv = np.array([iv for _, iv in self._spring_q])
        self._spring_k = self.spring[self._spring_iv]
        self._lower6 = np.tril_indices(6, -1)
        self._zero6 = np.zeros(6)
        self._zero6.flags.writeable = False

    # -- one evaluation ---------------------------------------------------------------------------
    def _evaluate(self, pose: pin.SE3, nu: np.ndarray, qf, vf, af, S, rates, record=True):
        """ν̇ and what the run records, at the body's pose and twist with the fins at (qf, vf,
        af); ν̇ alone (and None) with ``record`` False (Heun's stage: the same ν̇)."""
        ff, d, hull = self.floating, self.data, self.hull
        q = np.concatenate([pin.SE3ToXYZQUAT(pose), qf])
        v = np.concatenate([nu, vf])
        a = np.concatenate([self._zero6, af])
        M = pin.crba(ff, d, q)  # its upper triangle
        Mbb = M[:6, :6].copy()
        Mbb[self._lower6] = Mbb.T[self._lower6]
        Mjb = M[:6, 6:].T
        r = pin.rnea(ff, d, q, v, a)
        loads = self.water.loads(qf, vf, af, nu, self._zero6)
        L = [loads[s] for s in SIDES]
        R = pose.rotation
        drag = hull.drag(nu)
        rhs = -r[:6] + drag - hull.added_mass_coriolis(nu) + hull.gravity_wrench(R) \
            + (L[0].wrench + L[1].wrench)
        Mfins = L[0].added_mass + L[1].added_mass
        nd = np.linalg.solve(Mbb + hull.added_mass_matrix + Mfins, rhs)
        if not record:
            return nd, None
        kinetic = pin.computeKineticEnergy(ff, d, q, v)
        psi = qf[self._spring_iq]
        # the joints' rows: M_jb ν̇ + (M q̈ + h)_j − Q_w,j (at ν̇) − the springs' −k ψ
        Mjoint = L[0].joint_added_mass + L[1].joint_added_mass
        tj = r[6:] - (L[0].joint + L[1].joint) + (Mjb + Mjoint) @ nd
        tj[self._spring_iv] += self._spring_k * psi
        tau = {s: S[s].T @ tj for s in SIDES}
        return nd, {
            "tau": tau, "servo_power": float(sum(tau[s] @ rates[s] for s in SIDES)),
            # at ν̇: the added mass's share, −(ν · M_bb ν̇ + q̇_j · M_jb ν̇) (power is linear in it)
            "water_power": L[0].power + L[1].power - float(nu @ (Mfins @ nd) + vf @ (Mjoint @ nd)),
            "drag_power": float(nu @ drag),
            "fin_wrench": {s: loads[s].wrench - loads[s].added_mass @ nd for s in SIDES},
            "kinetic": float(kinetic) + hull.added_mass_energy(nu),
            "potential": hull.potential(pose.translation, R)
            + 0.5 * float(self._spring_k @ (psi * psi))}

    def robot_configurations(self, run: SwimRun) -> np.ndarray:
        """The fins' joints at every sample of ``run`` (N, nq) as configurations of the robot's
        own model (:attr:`Robot.model`, which draws the meshes): the rear links' spins at 0, as
        locked in the swimming model; ψ2 and ψ3, free joints here, are mimics of ψ1 there (the
        gait gives all three ψ/3)."""
        rm = self.robot.model
        src, dst = [], []
        for j in range(1, self.model.njoints):
            jm = self.model.joints[j]
            jr = rm.joints[rm.getJointId(self.model.names[j])]
            if jr.nq == 0:  # a mimic: its q is the mimicked joint's
                continue
            src += range(jm.idx_q, jm.idx_q + jm.nq)
            dst += range(jr.idx_q, jr.idx_q + jr.nq)
        rows = np.array([run.fins.row(i) for i in range(len(run.t))])
        q = np.tile(pin.neutral(rm), (len(rows), 1))
        q[:, dst] = run.fins.q[rows][:, src]
        return q

    # -- the run ----------------------------------------------------------------------------------
    def run(self, gait: Gait, duration: float, rate: float = RATE, *,
            integrator: str = "heun", fins: PrescribedFins | None = None,
            check_limits: bool = True) -> SwimRun:
        """Swim ``gait`` for ``duration`` [s] from rest at the origin, level, at a fixed step of
        about 1/``rate`` (see the module's text); a gait that breaks a loop or joint limit raises
        :class:`LimitError` unless ``check_limits`` is False."""
        duration = positive_number("duration", duration, "s")
        if integrator not in INTEGRATORS:
            raise FinValueError(f"integrator = {integrator!r} must be one of "
                                f"{', '.join(INTEGRATORS)}")
        fins = fins or prescribe(self.robot, self.model, gait, rate, duration,
                                 check_limits=check_limits)
        h = fins.step
        steps = int(round(duration / h))
        n = steps + 1
        pose = pin.SE3.Identity()
        nu = np.zeros(6)
        rec = {k: np.empty(n) for k in ("servo_power", "water_power", "drag_power", "kinetic",
                                        "potential")}
        tau = {s: np.empty((n, 3)) for s in SIDES}
        rates = {s: np.empty((n, 3)) for s in SIDES}
        wrench = {s: np.empty((n, 6)) for s in SIDES}
        pos = np.empty((n, 3))
        quat = np.empty((n, 4))
        vel = np.empty((n, 6))
        acc = np.empty((n, 6))

        def at(i, pose, nu, record=True):
            j = fins.row(i)
            S = {s: fins.S[s][j] for s in SIDES}
            rt = {s: fins.rates[s][j] for s in SIDES}
            nd, out = self._evaluate(pose, nu, fins.q[j], fins.v[j], fins.a[j], S, rt, record)
            return nd, out, rt

        def record(i, pose, nu, nd, out, rt):
            pos[i] = pose.translation
            quat[i] = pin.SE3ToXYZQUAT(pose)[3:]
            vel[i] = nu
            acc[i] = nd
            for k in rec:
                rec[k][i] = out[k]
            for s in SIDES:
                tau[s][i] = out["tau"][s]
                rates[s][i] = rt[s]
                wrench[s][i] = out["fin_wrench"][s]

        nd, out, rt = at(0, pose, nu)
        for i in range(steps):
            record(i, pose, nu, nd, out, rt)
            if integrator == "euler":
                nu = nu + h * nd
                pose = pose * pin.exp6(pin.Motion(h * nu))
            else:
                nu1 = nu + h * nd
                pose1 = pose * pin.exp6(pin.Motion(h * nu))
                nd1, _, _ = at(i + 1, pose1, nu1, record=False)
                pose = pose * pin.exp6(pin.Motion(0.5 * h * (nu + nu1)))
                nu = nu + 0.5 * h * (nd + nd1)
            nd, out, rt = at(i + 1, pose, nu)
        record(steps, pose, nu, nd, out, rt)
        t = np.arange(n) * h
        Rs = [pin.Quaternion(x[3], x[0], x[1], x[2]).toRotationMatrix() for x in quat]
        rpy = np.array([pin.rpy.matrixToRpy(R) for R in Rs])
        rpy[:, 2] = np.unwrap(rpy[:, 2])
        world = np.array([R @ x[:3] for R, x in zip(Rs, vel)])
        fins_force = np.array([R @ (wrench["left"][i, :3] + wrench["right"][i, :3])
                               for i, R in enumerate(Rs)])
        drag_force = np.array([R @ self.hull.drag(x)[:3] for R, x in zip(Rs, vel)])
        return SwimRun(t=t, position=pos, orientation=quat, rpy=rpy, velocity=vel,
                       world_velocity=world, acceleration=acc, tau=tau, rates=rates,
                       servo_power=rec["servo_power"], water_power=rec["water_power"],
                       drag_power=rec["drag_power"], fin_wrench=wrench,
                       kinetic=rec["kinetic"], potential=rec["potential"],
                       fins_force=fins_force, drag_force=drag_force, fins=fins, gait=gait, hull=self.hull,
                       mass=self.mass, integrator=integrator)
