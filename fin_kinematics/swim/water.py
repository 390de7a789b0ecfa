"""The water's loads on the swimming manta's fins: the interface and the strip model behind it.

**The interface** (:class:`FinWater`): a water model is given, at one instant, the fins'
configuration, velocity and acceleration ``q, v, a`` of the *fixed-base* robot model (the fins'
joints relative to the hull: :attr:`FinWater.model`, the manta URDF without mimic joints, the
rear links' spins locked) and the body's twist ν = (V, Ω) and its rate ν̇ (body axes, Pinocchio's
LOCAL free-flyer convention, so the inertial acceleration of the body's origin is V̇ + Ω × V).
It returns, per fin, a :class:`FinLoads`: the water's generalized forces on the fixed model's
joints, the wrench on the body (about base_link's origin, body axes), the water's power on the
fin, and the loads' linear dependence on ν̇ (their added mass), which the integrator treats
implicitly. A panel's velocity relative to still water is the fin's own plus the body's rigid
motion there, V + Ω × r.

**The strip model** (:class:`StripWater`): :mod:`fin_kinematics.dynamics.hydro`'s quasi-steady
normal-force panels (tip plate and skin; the same planform, C_N and flat-plate added mass),
generalised to a moving body: on a panel at r (body axes) with unit normal n,

.. math::  F = -\\tfrac12 ρ C_N A |w_n| w_n \\, n - m_a (a·n) \\, n, \\quad
           w = V + Ω × r + v_{rel}, \\quad
           a = V̇ + Ω × V + Ω̇ × r + Ω × (Ω × r) + 2 Ω × v_{rel} + a_{rel},

with v_rel, a_rel the panel's velocity and classical acceleration relative to the hull. All of
it comes from one Pinocchio pass on the *floating* model at q = (identity pose, q),
v = (ν, q̇), a = (ν̇, q̈): its frame velocities and classical accelerations are then the inertial
ones in body axes. The loads are Jᵀ F through each panel's Jacobian on that model: the tip plate's
through ``compliant_3``'s, the skin's through its four corners' with the bilinear weights (O1 and
O5 are fixed to the hull, so their shares go to the body alone). The first six rows are the
body's wrench (Σ F, Σ r × F: the virtual work of a rigid displacement), the others the joints'.
The added mass with respect to ν̇ is Σ m_a (Jᵀn)(nᵀJ)'s first six columns (body rows:
Σ m_a g gᵀ with g = (n, r × n)).

With the body held (ν = ν̇ = 0) the loads are exactly :meth:`Hydro.loads`'s at U = 0; with the
body moving straight at V = (U, 0, 0) the panels' velocities are those of ``Water(forward_speed
= U)`` (the tests check both).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import pinocchio as pin

from ..dynamics.hydro import Water, _cross, normal_force, skin_grid, tip_planform
from ..errors import FinValueError
from ..threads import ThreadData

SIDES = ("left", "right")


@dataclass(frozen=True)
class FinLoads:
    """The water's loads on one fin at one instant (SI).

    Attributes:
        joint: generalized forces on the fixed-base model's joints (nv,) [N m or N].
        wrench: the force and moment on the body (6,) [N, N m], about base_link's origin, body
            axes (the fin root's reaction: what the fin's water pushes the hull with).
        power: the water's power on the fin, Σ F · w [W] (negative: the fin works the water).
        added_mass: −∂wrench/∂ν̇ (6, 6) [kg, kg m, kg m²].
        joint_added_mass: −∂joint/∂ν̇ (nv, 6).
        force: the resultant Σ F in body axes (3,) [N] (also ``wrench[:3]``).
    """

    joint: np.ndarray
    wrench: np.ndarray
    power: float
    added_mass: np.ndarray
    joint_added_mass: np.ndarray

    @property
    def force(self) -> np.ndarray:
        return self.wrench[:3]

    def at(self, body_acceleration: np.ndarray) -> "FinLoads":
        """The loads with ν̇ added to the one they were evaluated at (linear in ν̇)."""
        nd = np.asarray(body_acceleration, dtype=float)
        return FinLoads(self.joint - self.joint_added_mass @ nd,
                        self.wrench - self.added_mass @ nd, self.power, self.added_mass,
                        self.joint_added_mass)


class FinWater(Protocol):
    """What the swimming dynamics asks of a water model (see the module's text)."""

    model: pin.Model

    def loads(self, q: np.ndarray, v: np.ndarray, a: np.ndarray, body_velocity: np.ndarray,
              body_acceleration: np.ndarray) -> dict[str, FinLoads]:
        """Each fin's :class:`FinLoads` (``"left"``, ``"right"``)."""
        ...


def setup_swimming_water(water_model, robot, water: Water, params: dict | None, model: str,
                         which: str) -> None:
    """What both swimming water models set on ``water_model``: the fluid (``water``, whose
    ``model`` must be ``model`` and whose forward speed must be 0: the body's own velocity is
    the flow), the fin's design ``params`` (default: the robot's, or the packaged ones), the fixed and floating robot models, per-thread
    data and the floating base's origin."""
    from ..description.parameters import default_parameters
    if water.model != model:
        raise FinValueError(f"model = {water.model!r}: {which}")
    if water.forward_speed != 0.0:
        raise FinValueError(f"forward_speed = {water.forward_speed:g} m/s: a swimming body "
                            f"makes its own flow; give 0")
    water_model.water = water
    water_model.params = dict(getattr(robot, "params", None) or default_parameters(),
                              **(params or {}))
    water_model.model, water_model.floating_model = robot.swimming_models()
    water_model._data = ThreadData(water_model.floating_model)
    water_model._origin = np.array([0, 0, 0, 0, 0, 0, 1.0])


def floating_kinematics(water_model, q, v, a, body_velocity, body_acceleration):
    """The floating model's kinematics for a swimming water model (set up by
    :func:`setup_swimming_water`): the body's pose taken as the world, its twist ν and rate ν̇
    [body axes] and the fixed model's q, v, a; frame placements and joint Jacobians updated.
    Returns (model, data)."""
    m, d = water_model.floating_model, water_model.data
    nu = np.asarray(body_velocity, dtype=float)
    nd = np.asarray(body_acceleration, dtype=float)
    qf = np.concatenate([water_model._origin, q])
    pin.forwardKinematics(m, d, qf, np.concatenate([nu, v]), np.concatenate([nd, a]))
    pin.computeJointJacobians(m, d, qf)
    pin.updateFramePlacements(m, d)
    return m, d


class StripWater:
    """The normal-force strip model of :mod:`fin_kinematics.dynamics.hydro` (``model="normal"``)
    on both fins of a swimming body.

    Args:
        robot: the :class:`~fin_kinematics.robot.Robot` (its URDF and fins' names).
        water: the fluid and the strip model's choices (``forward_speed`` must be 0: the body's
            own velocity is the flow).
        params: the fin's design parameters (the tip plate's planform).
    """

    def __init__(self, robot, water: Water | None = None, params: dict | None = None):
        water = water or Water(model="normal")
        setup_swimming_water(self, robot, water, params, "normal",
                             "StripWater is the normal-force strip model; BladeWater the "
                             "blade-element one")
        self.frames = {}
        m = self.floating_model  # frames of the floating model (the fixed one's, one root more)
        for side, fin in robot.fins.items():
            pre = fin.prefix
            self.frames[side] = {
                "tip": m.getFrameId(pre + "compliant_3"), "E": m.getFrameId(pre + "theta_2"),
                "B": m.getFrameId(fin.ball.frame_n), "O1": m.getFrameId(pre + "theta_1"),
                "O5": m.getFrameId(pre + "theta_5")}
        self.tip_centres, self.tip_areas, self.tip_mass = tip_planform(
            self.params, water.strips, water.chord_panels)
        self.skin = water.planform == "tip+skin"
        self.grid = skin_grid(water.strips, water.chord_panels)
        u, w = self.grid[0], self.grid[1]
        self._weights = np.column_stack([(1 - u) * (1 - w), u * (1 - w), u * w, (1 - u) * w])
        # a mirrored fin's links carry its lateral offsets mirrored (y -> -y in compliant_3's
        # frame): its tip plate's planform too, the side of the tip frame from the plate's
        d = m.createData()
        pin.framesForwardKinematics(m, d, pin.neutral(m))
        self.tip = {}
        for side, fin in robot.fins.items():
            tip = d.oMf[self.frames[side]["tip"]].actInv(d.oMf[m.getFrameId(fin.prefix
                                                                              + "fin_tip")])
            c = self.tip_centres * np.array([1.0, math.copysign(1.0, tip.translation[1]), 1.0])
            # the panels' unit generalized normals (e_z, c × e_z) in compliant_3's frame
            h = np.column_stack([np.zeros((len(c), 2)), np.ones(len(c)), c[:, 1], -c[:, 0],
                                 np.zeros(len(c))])
            self.tip[side] = (c, h)

    @property
    def data(self) -> pin.Data:
        return self._data.get()

    def loads(self, q, v, a, body_velocity, body_acceleration) -> dict[str, FinLoads]:
        """Both fins' loads (see :class:`FinWater`): the floating model's kinematics at the body's
        pose taken as the world (loads do not depend on where the body is), so every frame's
        velocity and classical acceleration is inertial, in body axes."""
        m, d = floating_kinematics(self, q, v, a, body_velocity, body_acceleration)
        return {side: self._fin(m, d, side) for side in SIDES}

    def _fin(self, m, d, side) -> FinLoads:
        wat = self.water
        rho, cn = wat.density, wat.c_n
        fr = self.frames[side]
        LOCAL, LWA = pin.LOCAL, pin.LOCAL_WORLD_ALIGNED
        # -- the tip plate (panels at c in compliant_3's z = 0 plane, normal its z): the normal
        # velocity is h · twist and (ω × (ω × c))_z = ω_z (ω · c), with h = (e_z, c × e_z)
        c, h = self.tip[side]
        fid = fr["tip"]
        tw = pin.getFrameVelocity(m, d, fid, LOCAL).vector
        ac = pin.getFrameClassicalAcceleration(m, d, fid, LOCAL).vector
        J = pin.getFrameJacobian(m, d, fid, LOCAL)
        wn = h @ tw
        a_n = h @ ac + tw[5] * (c[:, 0] * tw[3] + c[:, 1] * tw[4])
        mass = rho * self.tip_mass if wat.added_mass else np.zeros_like(self.tip_mass)
        fn = -normal_force(rho, cn, self.tip_areas, wn) - mass * a_n
        hJ = h @ J
        Q = hJ.T @ fn
        power = float(fn @ wn)
        Madd = (hJ * mass[:, None]).T @ hJ[:, :6]
        # -- the skin: bilinear between O1, E, B, O5, each panel moving with its corners' weights
        if self.skin:
            ids = [fr[n] for n in ("O1", "E", "B", "O5")]
            corners = np.array([d.oMf[i].translation for i in ids])
            u, w, du, dw = self.grid
            o1, e, b, o5 = corners
            pu = (1 - w)[:, None] * (e - o1) + w[:, None] * (b - o5)
            pw = (1 - u)[:, None] * (o5 - o1) + u[:, None] * (b - e)
            cross = _cross(pu, pw)
            norm = np.sqrt((cross * cross).sum(1))
            nrm = cross / norm[:, None]
            areas = norm * du * dw
            chord = np.sqrt((pw * pw).sum(1))
            width = np.sqrt((pu * pu).sum(1)) * du
            Wt = self._weights
            vc = np.array([pin.getFrameVelocity(m, d, i, LWA).linear for i in ids])
            acc = np.array([pin.getFrameClassicalAcceleration(m, d, i, LWA).linear for i in ids])
            Jc = np.array([pin.getFrameJacobian(m, d, i, LWA)[:3] for i in ids])
            wn = ((Wt @ vc) * nrm).sum(1)
            a_n = ((Wt @ acc) * nrm).sum(1)
            ms = (rho * 0.25 * math.pi * chord ** 2 * width * dw if wat.added_mass
                  else np.zeros_like(areas))
            fn = -normal_force(rho, cn, areas, wn) - ms * a_n
            # the panels' normal Jacobians: Σ_k w_pk n_pᵀ J_k (one product)
            nJ = (Wt[:, :, None] * nrm[:, None, :]).reshape(len(u), 12) @ Jc.reshape(12, -1)
            Q = Q + nJ.T @ fn
            power += float(fn @ wn)
            Madd = Madd + (nJ * ms[:, None]).T @ nJ[:, :6]
        return FinLoads(Q[6:], Q[:6], power, Madd[:6], Madd[6:])
