"""Loads from the water on the fin's wetted surfaces: two quasi-steady strip models.

``model="blade"`` (default) is the blade-element model with circulation of
:mod:`fin_kinematics.dynamics.blade` (lift and drag by the local angle of attack, the leading
edge's attached/separated blend, rotational circulation, added mass), one point per spanwise strip;
``model="normal"`` is the normal-force model below (no circulation), kept for comparison.

The normal-force model:

Two surfaces are wetted:

- the **tip plate**, the rigid carbon plate on ``compliant_3``: the planform of the meshes
  (y from ``H3_petg`` to ``H3``, leading edge x = x_le (1 − η²), chord c_tip √(1 − η), with
  η ∈ [0, 1] from root to tip), normal to its plane (z of ``compliant_3``);
- the **skin** the paper stretches over the mechanism, read as the quadrilateral between the
  motor axis at joint I (O1), the lateral link's end (E, the connector pivot), the ball joint
  (B = m = n) and the motor axis at joint V (O5). O1 and O5 are fixed; E moves with the
  lateral link, B with the connector. The skin is the bilinear surface through the four corners,
  so it stretches and twists as the fin pitches; at rest it is the l0 × L1 rectangle.

Each surface is cut into ``strips`` spanwise strips, each strip into ``chord_panels`` panels. On
a panel of area A with unit normal n, at the panel centre's velocity v relative to the water
(the body swims forward at U along +x, so the water meets the fin at −U x) and acceleration a:

.. math::  F = -\\tfrac12 ρ C_N A \\, |v·n| \\, (v·n) \\, n \\; - \\; m_a (a·n) \\, n,
           \\qquad m_a = ρ \\frac{π c^2}{4} \\frac{Δs}{n_{chord}}

(a normal force against the motion, and the 2-D flat plate's added mass of the strip of chord
c and width Δs, shared by its panels). The loads reach the joints as generalized forces through
Pinocchio's frame Jacobians: on the tip plate as one wrench on ``compliant_3``; on the skin as
point forces at E (on the lateral link) and B (on the connector), each panel's force shared by the
corners with the bilinear weights of its centre (what the panel's virtual work gives).

Its limits: no circulation (so almost no thrust: a normal force on a plate that does not pitch
has no component along the swimming direction); the tip plate is rigid.

The blade-element model (``model="blade"``) takes the same two surfaces, one strip per spanwise
cut, each with its own chord line and its own velocity at the mid-chord:

- on the tip plate, strip j spans η ∈ [j, j+1]/strips, its chord line runs from the leading edge
  (x_le(η), y(η), 0) along −x of ``compliant_3``, its area and added mass are the planform's exact
  integrals (its chord c = area / width);
- on the skin, strip u runs from the front edge (1 − u) O1 + u E to the rear edge
  (1 − u) O5 + u B: its chord line follows the skin as it pitches and twists, and its nose-up pitch
  rate is ω_p = u (v_E − v_B)·n̂ / c.

The forces reach the joints as before: on the tip plate as one wrench on ``compliant_3``, on the
skin as point forces shared by E and B with the bilinear weights of the point where they act.

**The tip plate's chordwise flexibility** (``tip="flexible"``, default; ``"rigid"``). The carbon
plate is a thin plate (t = ``tip_thickness``, E = ``plate_modulus``, ν = ``plate_poisson``) held
at its root and leading edge; each strip bends chordwise as a cantilever from its leading edge,
which turns its chord line by φ about the leading edge. Under a uniform pressure the chord line
(leading to trailing edge) of a cantilever of length c turns by φ = M c / (4 D w), M the load's
moment about the clamped edge, D = E t³ / (12 (1 − ν²)) the plate's bending stiffness and w the
strip's width: a torsional spring k = 4 D w / c per strip. Per sample φ solves k φ = M(φ)
quasi-statically (secant iterations to 1e-11 rad), M the moment of the circulatory force at the
deflected chord line; the deflection's own rate and the added-mass pressure are left out of the balance
(so the loads stay affine in the accelerations), and the forces act on the rigid plate's points
(so their power is the plate's virtual work).

**The wake's lag** (``wake="theodorsen"``, the blade model, optional): over a run of whole
periods at U > 0, each strip's circulation lagged harmonic by harmonic by Theodorsen's C(k) at
its own chord (:func:`~.blade.wake_lag`; the skin's strips at their mean chord over the run);
the default stays quasi-steady, since the lag needs the whole periodic run in one batch (a
run's samples are no longer independent, and :meth:`Hydro.loads`, sample by sample,
cannot have it).

Limits of both: quasi-steady by default (no wake or vortex shedding); the added mass is the
strip's translation only (no pitching added inertia); the lateral and rear links and the PETG
sheets are not wetted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np
import pinocchio as pin

from ..errors import FinValueError
from ..threads import ThreadData
from ..validation import finite_number, positive_number
from . import blade

#: Fresh water at 20 °C [kg/m³]; sea water 1025 kg/m³; air at 20 °C, sea level, 1.204 kg/m³.
FRESH_WATER = 1000.0
SEA_WATER = 1025.0
AIR = 1.204
#: Normal-force coefficient of a flat plate broadside to the flow: about 1.2 for a plate of
#: aspect ratio 1-5, 2.0 for an infinitely long one (Hoerner, *Fluid-Dynamic Drag*, 1965, ch. 3).
C_N = 1.28
#: Strips per surface along the span, and panels per strip along the chord (defaults; the
#: blade model takes one point per strip and ignores ``chord_panels``).
STRIPS = 10
CHORD_PANELS = 4
#: Wetted surfaces.
PLANFORMS = ("tip+skin", "tip")
#: The strip models: the blade-element model with circulation (default), the normal-force one.
MODELS = ("blade", "normal")
#: The tip plate: bending chordwise under the water (default) or rigid (the blade model only).
TIPS = ("flexible", "rigid")
#: The circulation's time history: quasi-steady (default) or lagged by Theodorsen's wake over a
#: periodic run (the blade model; :mod:`.blade`).
WAKES = ("quasi-steady", "theodorsen")
#: The carbon tip plate's flexural modulus [Pa] and Poisson's ratio: a woven carbon-epoxy sheet,
#: 45-70 GPa and 0.05-0.1 (manufacturers' data sheets for 1-2 mm plates).
PLATE_MODULUS = 50e9
PLATE_POISSON = 0.1
#: Most secant iterations of the tip plate's deflection per sample, and their tolerance [rad].
FLEX_ITERATIONS = 50
FLEX_TOLERANCE = 1e-11


@dataclass(frozen=True)
class Water:
    """The fluid and the strip model's choices (SI).

    Attributes:
        density: ρ [kg/m³] (:data:`FRESH_WATER` by default; :data:`SEA_WATER`; :data:`AIR`).
        c_n: the flat plate's normal-force coefficient C_N (C_N90 of the blade model; default
            :data:`C_N`).
        forward_speed: U [m/s] ≥ 0 of the body along +x (0: hovering or tethered).
        strips, chord_panels: the discretisation of each surface.
        planform: ``"tip+skin"`` (default) or ``"tip"`` (the skin left out).
        added_mass: include the flat plate's added mass.
        model: ``"blade"`` (default) or ``"normal"`` (see the module's text).
        tip: ``"flexible"`` (default) or ``"rigid"``: the tip plate's chordwise bending (blade).
        c_d0: the plates' profile drag (:data:`~.blade.C_D0`).
        stall_angle, stall_width: the leading edge's blend α_s, Δα [rad] (:mod:`.blade`).
        lift_scale: a factor on the attached circulation (1: quasi-steady; Theodorsen's |C(k)|
            lies in [0.5, 1]).
        c_rot: the rotational-circulation coefficient (:data:`~.blade.C_ROT`).
        wake: ``"quasi-steady"`` (default) or ``"theodorsen"``: each strip's circulation lagged
            by Theodorsen's C(k) harmonic by harmonic (:func:`~.blade.wake_lag`; the blade model
            at U > 0 over a run of whole periods, batched; none at U = 0).
        aspect_ratio: the fin's AR for the lift slope and induced drag; None: 2 b² / S from the
            planform at rest (b the span from the motor axis to the tip, S the wetted area).
        plate_modulus, plate_poisson: the tip plate's E [Pa] and ν (:data:`PLATE_MODULUS`).
    """

    density: float = FRESH_WATER
    c_n: float = C_N
    forward_speed: float = 0.0
    strips: int = STRIPS
    chord_panels: int = CHORD_PANELS
    planform: str = "tip+skin"
    added_mass: bool = True
    model: str = "blade"
    tip: str = "flexible"
    c_d0: float = blade.C_D0
    stall_angle: float = blade.STALL_ANGLE
    stall_width: float = blade.STALL_WIDTH
    lift_scale: float = 1.0
    c_rot: float = blade.C_ROT
    wake: str = "quasi-steady"
    aspect_ratio: float | None = None
    plate_modulus: float = PLATE_MODULUS
    plate_poisson: float = PLATE_POISSON

    def __post_init__(self):
        positive_number("density", self.density, "kg/m^3")
        positive_number("c_n", self.c_n, "")
        u = finite_number("forward_speed", self.forward_speed, "m/s", ">= 0")
        if u < 0:
            raise FinValueError(f"forward_speed = {u!r} m/s must be >= 0: the body swims "
                                f"forward along +x (0: hovering)")
        for name in ("strips", "chord_panels"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= 1000:
                raise FinValueError(f"{name} = {v!r} must be an integer in [1, 1000]")
        for name, choices in (("planform", PLANFORMS), ("model", MODELS), ("tip", TIPS),
                              ("wake", WAKES)):
            v = getattr(self, name)
            if v not in choices:
                raise FinValueError(f"{name} = {v!r} must be one of {', '.join(choices)}")
        for name, low, high, unit in (("c_d0", 0.0, 1.0, ""),
                                      ("stall_angle", 0.0, math.pi / 2, "rad"),
                                      ("lift_scale", 0.0, 2.0, ""), ("c_rot", 0.0, 10.0, ""),
                                      ("plate_poisson", 0.0, 0.5, "")):
            v = finite_number(name, getattr(self, name), unit, f"[{low:g}, {high:.4g}]")
            if not low <= v <= high:
                raise FinValueError(f"{name} = {v!r}{' ' + unit if unit else ''} must lie in "
                                    f"[{low:g}, {high:.4g}]")
        positive_number("stall_width", self.stall_width, "rad")
        positive_number("plate_modulus", self.plate_modulus, "Pa")
        if self.aspect_ratio is not None:
            positive_number("aspect_ratio", self.aspect_ratio, "")

    def with_(self, **changes) -> "Water":
        return replace(self, **changes)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b for (3,) or (n, 3) arrays (np.cross costs more at these sizes)."""
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    bx, by, bz = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx], axis=-1)


def normal_force(density: float, c_n: float, area: float, normal_speed):
    """½ ρ C_N A |v_n| v_n [N]: the magnitude along the normal of the force *of* the plate on
    the water (the water's force on the plate is its opposite)."""
    v = np.asarray(normal_speed, dtype=float)
    return 0.5 * density * c_n * area * np.abs(v) * v


def tip_planform(params: dict[str, float], strips: int, chord_panels: int):
    """Panels of the tip plate in the ``compliant_3`` frame: centres (n, 3) [m], areas (n,)
    [m²] and added masses per unit density (n,) [m³]. Strip areas are the planform's exact
    integrals, so the total area does not depend on the strip count."""
    y0, y1 = params["H3_petg"], params["H3"]
    c0, xle0 = params["tip_chord"], params["leading_edge"]
    eta = np.linspace(0.0, 1.0, strips + 1)
    # ∫ c dy over a strip, with c = c0 sqrt(1 - eta), dy = (y1 - y0) d eta
    area = (2.0 / 3.0) * c0 * (y1 - y0) * ((1 - eta[:-1]) ** 1.5 - (1 - eta[1:]) ** 1.5)
    # ∫ pi c^2 / 4 dy (the strip's added mass per unit density)
    mass = 0.25 * math.pi * c0 ** 2 * (y1 - y0) * 0.5 * ((1 - eta[:-1]) ** 2 - (1 - eta[1:]) ** 2)
    # the strip's centroid along the span and its chord there
    em = 0.5 * (eta[:-1] + eta[1:])
    y = y0 + (y1 - y0) * em
    chord = c0 * np.sqrt(1.0 - em)
    x_le = xle0 * (1.0 - em ** 2)
    s = (np.arange(chord_panels) + 0.5) / chord_panels
    x = x_le[:, None] - chord[:, None] * s[None, :]
    centres = np.column_stack([x.ravel(), np.repeat(y, chord_panels), np.zeros(x.size)])
    return (centres, np.repeat(area / chord_panels, chord_panels),
            np.repeat(mass / chord_panels, chord_panels))


@lru_cache(maxsize=16)
def skin_grid(strips: int, chord_panels: int):
    """Bilinear parameters of the skin's panel centres: u (span, O1-O5 edge = 0, E-B edge = 1),
    w (chord, front edge O1-E = 0, rear edge O5-B = 1), and the cell sizes du, dw (made once
    per grid, read-only)."""
    u = (np.arange(strips) + 0.5) / strips
    w = (np.arange(chord_panels) + 0.5) / chord_panels
    uu, ww = np.meshgrid(u, w, indexing="ij")
    uu, ww = uu.ravel(), ww.ravel()
    uu.flags.writeable = ww.flags.writeable = False
    return uu, ww, 1.0 / strips, 1.0 / chord_panels


def skin_corners(model: pin.Model, data: pin.Data, frames: dict[str, int]) -> np.ndarray:
    """World positions (4, 3) of the skin's corners O1, E, B, O5 (frame placements updated)."""
    return np.array([data.oMf[frames[n]].translation for n in ("O1", "E", "B", "O5")])


def skin_panels(corners: np.ndarray, u, w, du: float, dw: float):
    """Panel centres (n, 3), unit normals (n, 3), areas (n,), chord lengths (n,) and span widths
    (n,) of the bilinear skin through ``corners`` (O1, E, B, O5)."""
    o1, e, b, o5 = corners
    u = u[:, None]
    w = w[:, None]
    p = (1 - u) * (1 - w) * o1 + u * (1 - w) * e + u * w * b + (1 - u) * w * o5
    pu = (1 - w) * (e - o1) + w * (b - o5)
    pw = (1 - u) * (o5 - o1) + u * (b - e)
    cross = _cross(pu, pw)
    norm = np.linalg.norm(cross, axis=1)
    return (p, cross / norm[:, None], norm * du * dw, np.linalg.norm(pw, axis=1),
            np.linalg.norm(pu, axis=1) * du)


def tip_strips(params: dict[str, float], strips: int):
    """The tip plate's blade-element strips in the ``compliant_3`` frame: leading-edge points
    (S, 3) [m] at each strip's centroid span, areas (S,) [m²], chords (S,) [m] (area / width),
    widths (S,) [m] and added masses per unit density (S,) [m³] (exact planform integrals)."""
    centres, area, mass = tip_planform(params, strips, 1)
    eta = np.linspace(0.0, 1.0, strips + 1)
    em = 0.5 * (eta[:-1] + eta[1:])
    width = np.full(strips, (params["H3"] - params["H3_petg"]) / strips)
    le = np.column_stack([params["leading_edge"] * (1.0 - em ** 2), centres[:, 1],
                          np.zeros(strips)])
    return le, area, area / width, width, mass


def plate_stiffness(params: dict[str, float], water: "Water", chord, width) -> np.ndarray:
    """k = 4 D w / c [N m/rad] per strip: the chord line's rotation of a plate strip of width w
    bending chordwise as a cantilever of length c under a uniform pressure (tip deflection
    q c⁴ / (8 D), moment q c² / 2), D = E t³ / (12 (1 − ν²))."""
    t = params["tip_thickness"]
    D = water.plate_modulus * t ** 3 / (12.0 * (1.0 - water.plate_poisson ** 2))
    return 4.0 * D * np.asarray(width) / np.asarray(chord)


def plate_deflection(at, moment, stiffness, phi, plate_modulus: float, state=None):
    """The tip strips' chordwise deflection φ [rad] with k φ = M(φ) (the module's text), by the
    secant method from the fixed-point step φ1 = M(0) / k; each strip stops on its own step
    (|step| ≤ :data:`FLEX_TOLERANCE`), so a sample's result does not depend on its batch.

    Args: ``at(φ)`` the strips' state at φ, ``moment(state)`` its moment M [N m] about the
    leading edge (nose-up), ``stiffness`` k [N m/rad] broadcast against φ, ``phi`` the start
    (zeros), ``plate_modulus`` [Pa] for the message, ``state``: ``at(phi)`` if known.
    Returns (φ, ``at(φ)``). Raises
    FinValueError when it does not converge in :data:`FLEX_ITERATIONS` (the plate diverges)."""
    kk = stiffness
    state = at(phi) if state is None else state
    g_old = -moment(state)  # g(φ) = k φ − M(φ) at φ = 0
    phi_old = phi
    phi = -g_old / kk
    done = np.zeros(phi.shape, dtype=bool)
    for _ in range(FLEX_ITERATIONS):
        state = at(phi)
        g = kk * phi - moment(state)
        dg = g - g_old
        ok = np.abs(dg) > 1e-300
        if ok.all():  # the same values without the masks' cost
            step = g * (phi - phi_old) / dg
        else:
            step = np.where(ok, g * (phi - phi_old) / np.where(ok, dg, 1.0), g / kk)
        done |= np.abs(step) <= FLEX_TOLERANCE
        if done.all():
            return phi, state
        phi_old, g_old = phi, g
        phi = np.where(done, phi, phi - step)
    worst = float(np.abs(np.where(done, 0.0, step)).max()) if step.size else 0.0
    raise FinValueError(
        f"the tip plate's deflection does not converge (largest step "
        f"{worst:.3g} rad after {FLEX_ITERATIONS} iterations): the plate "
        f"(plate_modulus = {plate_modulus:g} Pa) is too soft for these loads; "
        f"stiffen it or use tip='rigid'")


def fin_aspect_ratio(params: dict[str, float]) -> float:
    """2 b² / S of the fin at rest: b from the motor axis to the tip, S the tip plate's and the
    skin's area (l0 × L1); the fin is one half of a wing whose other half is the other fin."""
    b = params["L1"] + params["H1"] + params["H2"] + params["H3"]
    tip = 2.0 / 3.0 * params["tip_chord"] * (params["H3"] - params["H3_petg"])
    return 2.0 * b * b / (tip + params["l0"] * params["L1"])


class Hydro:
    """The strip models on one fin's dynamics model (see the module's text).

    Args:
        model: the dynamics model (no mimic joints).
        frames: frame ids ``tip`` (``compliant_3``), ``O1``, ``E``, ``B``, ``O5``.
        params: the fin's design parameters (``urdf/fin_parameters.xacro``).
        water: the fluid and the model's choices.
        side: +1 for the left fin, −1 for the right one: the tip plate spans ±y of
            ``compliant_3`` (the right fin is the left one mirrored through the x-z plane).
    """

    def __init__(self, model: pin.Model, frames: dict[str, int], params: dict[str, float],
                 water: Water, side: float = 1.0):
        self.model = model
        self._data = ThreadData(model)  # per-thread Pinocchio data (see `data`)
        self.frames = frames
        self.water = water
        self.tip_centres, self.tip_areas, self.tip_mass = tip_planform(
            params, water.strips, water.chord_panels)
        self.side = 1.0 if side >= 0 else -1.0
        self.tip_centres[:, 1] *= self.side
        self.skin = water.planform == "tip+skin"
        self.grid = skin_grid(water.strips, water.chord_panels)
        self.blade = water.model == "blade"
        self.aspect_ratio = water.aspect_ratio or fin_aspect_ratio(params)
        self.slope = blade.lift_slope(self.aspect_ratio)
        (self.strip_le, self.strip_area, self.strip_chord, self.strip_width,
         self.strip_mass) = tip_strips(params, water.strips)
        self.strip_le[:, 1] *= self.side
        self.strip_stiffness = plate_stiffness(params, water, self.strip_chord, self.strip_width)
        self.flexible = self.blade and water.tip == "flexible"

    @property
    def data(self) -> pin.Data:
        """The calling thread's Pinocchio data of :attr:`model` (one per thread)."""
        return self._data.get()

    def loads(self, q: np.ndarray, v: np.ndarray, a: np.ndarray):
        """Generalized forces of the water on the open tree (nv,) [N m or N], the water's power
        on the fin [W], its resultant force (3,) [N] and its moment about the fin base's origin
        (3,) [N m] (world frame) at (q, v, a), sample by sample through Pinocchio's frame
        velocities (the reference for :meth:`run_loads`)."""
        m, d = self.model, self.data
        pin.forwardKinematics(m, d, q, v, a)
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        if self.blade:
            return self._blade_sample(m, d)
        return self._normal_sample(m, d)

    def _blade_sample(self, m, d):
        from types import SimpleNamespace
        fr = self.frames
        ft = fr["tip"]
        LWA, LOCAL = pin.LOCAL_WORLD_ALIGNED, pin.LOCAL

        def point(n):
            return (pin.getFrameVelocity(m, d, fr[n], LWA).linear[None],
                    pin.getFrameClassicalAcceleration(m, d, fr[n], LWA).linear[None],
                    pin.getFrameJacobian(m, d, fr[n], LWA)[None, :3])

        E_v, E_a, E_J = point("E")
        B_v, B_a, B_J = point("B")
        k = SimpleNamespace(
            tip_R=d.oMf[ft].rotation[None], tip_p=d.oMf[ft].translation[None],
            tip_v=pin.getFrameVelocity(m, d, ft, LOCAL).vector[None],
            tip_a=pin.getFrameClassicalAcceleration(m, d, ft, LOCAL).vector[None],
            tip_J=pin.getFrameJacobian(m, d, ft, LOCAL)[None], E_v=E_v, E_a=E_a, E_J=E_J,
            B_v=B_v, B_a=B_a, B_J=B_J,
            corners=skin_corners(m, d, fr)[None], skin={})
        Q, power, force, moment = self._blade_run(k)
        return Q[0], float(power[0]), force[0], moment[0]

    def _normal_sample(self, m, d):
        wat = self.water
        rho, cn, U = wat.density, wat.c_n, wat.forward_speed
        Q = np.zeros(m.nv)
        power = 0.0
        # -- the tip plate: rigid, one wrench on compliant_3 -------------------------------------
        fid = self.frames["tip"]
        R = d.oMf[fid].rotation
        vel = pin.getFrameVelocity(m, d, fid, pin.LOCAL)
        acc = pin.getFrameClassicalAcceleration(m, d, fid, pin.LOCAL)
        w_, v0, al, a0 = vel.angular, vel.linear, acc.angular, acc.linear
        p = self.tip_centres
        vp = v0 + _cross(w_, p)
        ap = a0 + _cross(al, p) + _cross(w_, _cross(w_, p))
        rel = vp + U * R[0]  # + U x (world) in the local frame: R^T x = first row of R
        vn = rel[:, 2]
        fn = -normal_force(rho, cn, self.tip_areas, vn)
        if wat.added_mass:
            fn = fn - rho * self.tip_mass * ap[:, 2]
        F = np.zeros_like(p)
        F[:, 2] = fn
        wrench = np.concatenate([F.sum(0), _cross(p, F).sum(0)])
        J = pin.getFrameJacobian(m, d, fid, pin.LOCAL)
        Q += J.T @ wrench
        power += float(np.sum(F * vp))
        t = d.oMf[fid].translation
        force = R @ wrench[:3]
        moment = _cross(t, force) + R @ wrench[3:]
        # -- the skin: bilinear, point forces at E and B ---------------------------------------
        if self.skin:
            fr = self.frames
            corners = skin_corners(m, d, fr)
            u, w, du, dw = self.grid
            centres, normals, areas, chord, width = skin_panels(corners, u, w, du, dw)
            lv = np.zeros((4, 3))
            la = np.zeros((4, 3))
            for i, n in ((1, "E"), (2, "B")):
                lv[i] = pin.getFrameVelocity(m, d, fr[n], pin.LOCAL_WORLD_ALIGNED).linear
                la[i] = pin.getFrameClassicalAcceleration(m, d, fr[n],
                                                          pin.LOCAL_WORLD_ALIGNED).linear
            weights = np.column_stack([(1 - u) * (1 - w), u * (1 - w), u * w, (1 - u) * w])
            vp = weights @ lv
            ap = weights @ la
            rel = vp + np.array([U, 0.0, 0.0])
            vn = np.sum(rel * normals, axis=1)
            fn = -normal_force(rho, cn, areas, vn)
            if wat.added_mass:
                ma = rho * 0.25 * math.pi * chord ** 2 * width * dw
                fn = fn - ma * np.sum(ap * normals, axis=1)
            Fs = fn[:, None] * normals
            for i, n in ((1, "E"), (2, "B")):
                f = weights[:, i] @ Fs
                Jn = pin.getFrameJacobian(m, d, fr[n], pin.LOCAL_WORLD_ALIGNED)[:3]
                Q += Jn.T @ f
            power += float(np.sum(Fs * vp))
            force = force + Fs.sum(0)
            moment = moment + _cross(centres, Fs).sum(0)
        return Q, power, force, moment

    def run_loads(self, k, dt: float | None = None):
        """:meth:`loads` at N samples at once from their
        :class:`~fin_kinematics.dynamics.inverse_dynamics.FrameKinematics` ``k``: generalized
        forces (N, nv), the water's power (N,) [W], the resultant force (N, 3) [N] and its
        moment about the fin base's origin (N, 3) [N m], world frame. ``dt`` [s]: the uniform
        step when the samples cover whole periods (needed by ``wake="theodorsen"``)."""
        if self.blade:
            return self._blade_run(k, self._lag_needed(dt))
        return self._normal_run(k)

    def _lag_needed(self, dt):
        """dt when the wake's lag applies (``wake="theodorsen"`` at U > 0), else None."""
        wat = self.water
        if wat.wake == "quasi-steady" or wat.forward_speed == 0.0:
            return None
        if dt is None:
            raise FinValueError("wake = 'theodorsen' needs a run sampled uniformly over whole "
                                "periods (e.g. cpg_cycles, or signal(..., period=T) on [0, n T)) "
                                "of at most one block; use wake='quasi-steady' otherwise")
        return float(dt)

    def _lagger(self, dt, chord):
        if dt is None:
            return None
        U = self.water.forward_speed
        return lambda x: blade.wake_lag(x, chord, U, dt)

    # -- the blade-element model --------------------------------------------------------------
    def _kernel(self, W, e_c, n, s, chord, area, omega_p, lag=None):
        wat = self.water
        return blade.strip_forces(
            W, e_c, n, s, chord, area, omega_p, density=wat.density, slope=self.slope,
            aspect_ratio=self.aspect_ratio, c_n90=wat.c_n, c_d0=wat.c_d0,
            stall_angle=wat.stall_angle, stall_width=wat.stall_width,
            lift_scale=wat.lift_scale, c_rot=wat.c_rot, lag=lag)

    def tip_deflection(self, k) -> np.ndarray:
        """φ (N, S) [rad]: each tip strip's nose-up chordwise deflection at the samples of ``k``
        (zeros with ``tip="rigid"``), the quasi-static balance k φ = M(φ) of the module's text.
        Raises FinValueError when the iteration does not converge (the plate diverges)."""
        return self._tip_blade(k)[-1]

    def _tip_blade(self, k, dt=None):
        """The tip plate's strips at the samples of ``k`` (compliant_3's frame): the
        circulatory force (N, S, 3) and its point (N, S, 3), the added-mass force and its
        point, the rigid-body velocity field, and φ (N, S)."""
        wat = self.water
        v, a = k.tip_v, k.tip_a
        v0, om = v[:, None, :3], v[:, None, 3:]
        a0, al = a[:, None, :3], a[:, None, 3:]
        n_s = v.shape[0]
        le = self.strip_le[None]
        c = self.strip_chord[None]
        A = self.strip_area[None]
        ec0 = np.array([-1.0, 0.0, 0.0])
        n0 = np.array([0.0, 0.0, 1.0])
        s = np.array([0.0, -1.0, 0.0])  # n × e_c
        flow = -(wat.forward_speed * k.tip_R[:, 0, :])[:, None, :]  # −U x in the local frame
        omega_p = np.broadcast_to(np.einsum("nsk,k->ns", om, s), (n_s, c.size))
        phi = np.zeros((n_s, c.size))
        lag = self._lagger(dt, c)

        def at(phi):
            cp, sp = np.cos(phi)[..., None], np.sin(phi)[..., None]
            ec = cp * ec0 - sp * n0
            nn = cp * n0 + sp * ec0
            pm = le + 0.5 * c[..., None] * ec
            vel = v0 + _cross(om, pm)
            F, x_cp, _ = self._kernel(flow - vel, ec, nn, s, c, A, omega_p, lag)
            return F, x_cp, ec, nn, pm

        if self.flexible:
            phi, (F, x_cp, ec, nn, pm) = plate_deflection(
                at, lambda st: -st[1] * c * np.einsum("nsk,nsk->ns", st[0], st[3]),
                self.strip_stiffness[None], phi, wat.plate_modulus)
        else:
            F, x_cp, ec, nn, pm = at(phi)
        forces = [(F, le + (x_cp * c)[..., None] * ec)]
        if wat.added_mass:
            acc = a0 + _cross(al, pm) + _cross(om, _cross(om, pm))
            W = flow - (v0 + _cross(om, pm))
            for f, x in blade.added_mass_forces(W, ec, nn, np.einsum("nsk,nsk->ns", acc, nn),
                                                omega_p, wat.density * self.strip_mass[None]):
                forces.append((f, le + (x * c)[..., None] * ec))
        return forces, (v0, om), phi

    def _blade_run(self, k, dt=None):
        wat = self.water
        forces, (v0, om), _ = self._tip_blade(k, dt)
        f = sum(F.sum(1) for F, _ in forces)
        mom = sum(_cross(p, F).sum(1) for F, p in forces)
        Q = np.einsum("nij,ni->nj", k.tip_J, np.concatenate([f, mom], axis=1))
        power = sum(np.einsum("nsk,nsk->n", F, v0 + _cross(om, p)) for F, p in forces)
        R = k.tip_R
        force = np.einsum("nij,nj->ni", R, f)
        moment = _cross(k.tip_p, force) + np.einsum("nij,nj->ni", R, mom)
        if self.skin:
            c4 = k.corners
            o1, e, b, o5 = (c4[:, None, j] for j in range(4))
            u = ((np.arange(wat.strips) + 0.5) / wat.strips)[None, :, None]
            le = (1 - u) * o1 + u * e
            te = (1 - u) * o5 + u * b
            chord_v = te - le
            chord = np.sqrt(np.einsum("nsk,nsk->ns", chord_v, chord_v))
            ec = chord_v / chord[..., None]
            pu = 0.5 * (e - o1) + 0.5 * (b - o5)
            cr = _cross(np.broadcast_to(pu, chord_v.shape), chord_v)
            norm = np.sqrt(np.einsum("nsk,nsk->ns", cr, cr))
            nn = cr / norm[..., None]
            area = norm / wat.strips
            s = _cross(nn, ec)
            uE, uB = k.E_v[:, None], k.B_v[:, None]
            uu = u[..., 0]
            omega_p = uu * np.einsum("nsk,nsk->ns", uE - uB, nn) / chord
            v_mid = u * 0.5 * (uE + uB)
            flow = -v_mid - np.array([wat.forward_speed, 0.0, 0.0])
            lag = self._lagger(dt, chord.mean(0))
            Fs, x_cp, _ = self._kernel(flow, ec, nn, s, chord, area, omega_p, lag)
            forces = [(Fs, x_cp)]
            if wat.added_mass:
                a_mid = u * 0.5 * (k.E_a[:, None] + k.B_a[:, None])
                ma = wat.density * 0.25 * math.pi * chord * area  # ρ π c²/4 × width
                forces += blade.added_mass_forces(flow, ec, nn,
                                                  np.einsum("nsk,nsk->ns", a_mid, nn), omega_p, ma)
            fE = np.zeros_like(force)
            fB = np.zeros_like(force)
            for F, x in forces:
                # a point at chord fraction x of strip u moves with u (1 − x) v_E + u x v_B
                fE = fE + np.einsum("ns,nsk->nk", uu * (1.0 - x), F)
                fB = fB + np.einsum("ns,nsk->nk", uu * x, F)
                force = force + F.sum(1)
                moment = moment + _cross((1 - x)[..., None] * le + x[..., None] * te, F).sum(1)
            Q = Q + np.einsum("nkj,nk->nj", k.E_J, fE) + np.einsum("nkj,nk->nj", k.B_J, fB)
            power = power + np.einsum("nk,nk->n", fE, k.E_v) + np.einsum("nk,nk->n", fB, k.B_v)
        return Q, power, force, moment

    # -- the normal-force model -----------------------------------------------------------------
    def _normal_run(self, k):
        wat = self.water
        rho, cn, U = wat.density, wat.c_n, wat.forward_speed
        # -- the tip plate: one wrench on compliant_3 (local frame); the panels lie in its z = 0
        # plane, so with r = (x, y, 0): (ω × r)_z = ω_x y − ω_y x, (ω × (ω × r))_z = ω_z (ω · r)
        px, py = self.tip_centres[:, 0], self.tip_centres[:, 1]
        v, a = k.tip_v, k.tip_a
        wx, wy, wz = v[:, 3:4], v[:, 4:5], v[:, 5:6]
        vp_z = v[:, 2:3] + (wx * py - wy * px)
        fn = -normal_force(rho, cn, self.tip_areas, vp_z + U * k.tip_R[:, 0, 2:3])
        if wat.added_mass:
            ap_z = a[:, 2:3] + (a[:, 3:4] * py - a[:, 4:5] * px) + wz * (wx * px + wy * py)
            fn = fn - rho * self.tip_mass * ap_z
        fz = fn.sum(1)
        wrench = np.zeros((fz.size, 6))
        wrench[:, 2] = fz
        wrench[:, 3] = fn @ py
        wrench[:, 4] = -(fn @ px)
        Q = np.einsum("nij,ni->nj", k.tip_J, wrench)
        power = np.einsum("np,np->n", fn, vp_z)
        force = k.tip_R[:, :, 2] * fz[:, None]
        moment = _cross(k.tip_p, force) + np.einsum("nij,nj->ni", k.tip_R, wrench[:, 3:])
        # -- the skin: point forces at E and B ----------------------------------------------------
        if self.skin:
            u, w, du, dw = self.grid
            grid = (wat.strips, wat.chord_panels)
            if grid not in k.skin:
                c = k.corners
                o1, e, b, o5 = (c[:, None, j] for j in range(4))
                uu, ww = u[None, :, None], w[None, :, None]
                pu = (1 - ww) * (e - o1) + ww * (b - o5)
                pw = (1 - uu) * (o5 - o1) + uu * (b - e)
                cross = _cross(pu, pw)
                norm = np.linalg.norm(cross, axis=2)
                normals = cross / norm[..., None]
                chord = np.linalg.norm(pw, axis=2)
                width = np.linalg.norm(pu, axis=2) * du
                centres = ((1 - uu) * (1 - ww) * o1 + uu * (1 - ww) * e + uu * ww * b
                           + (1 - uu) * ww * o5)
                k.skin[grid] = (normals, norm * du * dw,
                                0.25 * math.pi * chord ** 2 * width * dw, centres)
            normals, areas, mass, centres = k.skin[grid]
            # a panel moves with the bilinear weights of E and B (O1 and O5 are fixed)
            wE, wB = u * (1 - w), u * w
            vE = np.einsum("nk,npk->np", k.E_v, normals)
            vB = np.einsum("nk,npk->np", k.B_v, normals)
            vp_n = wE * vE + wB * vB
            fn = -normal_force(rho, cn, areas, vp_n + U * normals[..., 0])
            if wat.added_mass:
                aE = np.einsum("nk,npk->np", k.E_a, normals)
                aB = np.einsum("nk,npk->np", k.B_a, normals)
                fn = fn - rho * mass * (wE * aE + wB * aB)
            fE = np.einsum("np,npk->nk", fn * wE, normals)
            fB = np.einsum("np,npk->nk", fn * wB, normals)
            Q = Q + np.einsum("nkj,nk->nj", k.E_J, fE) + np.einsum("nkj,nk->nj", k.B_J, fB)
            power = power + np.einsum("np,np->n", fn, vp_n)
            Fp = fn[..., None] * normals
            force = force + Fp.sum(1)
            moment = moment + _cross(centres, Fp).sum(1)
        return Q, power, force, moment

    def wetted_area(self, q: np.ndarray) -> float:
        """The wetted planform's area [m²] at ``q`` (one side)."""
        area = float(self.tip_areas.sum())
        if self.skin:
            pin.framesForwardKinematics(self.model, self.data, q)
            _, _, areas, _, _ = skin_panels(skin_corners(self.model, self.data, self.frames),
                                            *self.grid)
            area += float(areas.sum())
        return area


def fin_skin_corners(fin, q: np.ndarray) -> np.ndarray:
    """The skin's corners O1, E, B, O5 (4, 3) [m] in the fin's base frame at a configuration
    ``q`` of :attr:`Fin.model` (the loop closed): the motor axis at joint I, the connector pivot
    at the lateral link's end, the ball centre, the motor axis at joint V."""
    pre = fin.prefix
    return np.array([fin.frame_position(q, n) for n in
                     (pre + "theta_1", pre + "theta_2", fin.ball.frame_n, pre + "theta_5")])


def skin_surface(corners: np.ndarray, strips: int = STRIPS, chord_panels: int = CHORD_PANELS):
    """The bilinear skin through ``corners`` as a triangle mesh: vertices ((strips + 1) ·
    (chord_panels + 1), 3) [m] and faces (2 · strips · chord_panels, 3)."""
    o1, e, b, o5 = np.asarray(corners, dtype=float)
    u = np.linspace(0.0, 1.0, strips + 1)[:, None, None]
    w = np.linspace(0.0, 1.0, chord_panels + 1)[None, :, None]
    p = (1 - u) * (1 - w) * o1 + u * (1 - w) * e + u * w * b + (1 - u) * w * o5
    n = chord_panels + 1
    faces = []
    for i in range(strips):
        for j in range(chord_panels):
            a, c = i * n + j, (i + 1) * n + j
            faces += [(a, c, c + 1), (a, c + 1, a + 1)]
    return p.reshape(-1, 3), np.asarray(faces, dtype=np.uint32)
