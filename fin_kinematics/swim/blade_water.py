"""The blade-element model of :mod:`fin_kinematics.dynamics.hydro` (``model="blade"``, with
circulation, the leading edge's blend and the flexible tip plate) on both fins of a swimming
body, behind the :class:`~fin_kinematics.swim.water.FinWater` interface.

One Pinocchio pass on the *floating* model at the body's pose taken as the world, as in
:class:`~fin_kinematics.swim.water.StripWater`, gives every frame's velocity and classical
acceleration relative to still water, in body axes, the body's motion included. From them:

- **the tip plate**: :meth:`Hydro._tip_blade <fin_kinematics.dynamics.hydro.Hydro>` itself, fed
  ``compliant_3``'s inertial twist and acceleration (so the water's velocity relative to each
  strip, W = −(v + ω × r), holds the body's V + Ω × r) with no imposed stream
  (``forward_speed = 0``); its wrench reaches the joints and the body through ``compliant_3``'s
  Jacobian on the floating model;
- **the skin**: the blade strips of the bilinear skin O1-E-B-O5, strip u's chord line from
  (1 − u) O1 + u E to (1 − u) O5 + u B. On the held fin O1 and O5 are still and only E and B
  carry the skin (as in :mod:`~fin_kinematics.dynamics.hydro`); on the swimming body O1 and O5
  move with the hull, so a point at chord fraction x of strip u moves with
  (1 − u)(1 − x) v_O1 + u (1 − x) v_E + (1 − u) x v_O5 + u x v_B and its force reaches the four
  corners with those weights (those at O1 and O5 go to the body alone); the strip's pitch rate
  is (v_le − v_te) · n̂ / c.

**Added mass, implicit in ν̇.** Only the inertial part −m_a (a_mid · n̂) n̂ of each strip's
added-mass force depends on the accelerations, linearly through the mid-chord's Jacobian:
a_mid · n̂ = gᵀ (ν̇, q̈) + (terms of the velocities), g = Jᵀ_mid n̂. So −∂(loads)/∂ν̇ =
Σ m_a g g[:6]ᵀ, symmetric and positive semi-definite on the body's rows; the chordwise bending
φ of the tip plate balances the circulatory moment alone and does not depend on ν̇.

Both fins are evaluated as one batch: the right tip plate is the left one mirrored through the
x-z plane, so the left fin's strips take it as a second sample seen in a mirror; the two skins
are stacked on a leading axis.

With the body held (ν = ν̇ = 0) the loads are :meth:`Hydro.loads`'s at U = 0; with the body
moving straight at V = (U, 0, 0), those of ``Water(forward_speed = U)`` (the tests check both).

**The fast path** (:meth:`BladeWater.loads`; :meth:`BladeWater.reference_loads` is the
evaluation above, force by force, kept as its check: the tests hold them equal to 1e-10, strip
model choices, configurations and a whole run). The same equations, fewer numpy calls:

- every strip works in its own axes (ê_c, n̂): the kernel takes the water's components w_n, w_c
  (:func:`~fin_kinematics.dynamics.blade.strip_components`) and every force is two numbers
  along them, so wrenches and corner forces are sums of components times fixed vectors;
- with the body's pose as the world, placements and Jacobians depend on the fins'
  configuration q alone and every velocity is J (ν, q̇) (:meth:`BladeWater._geometry`): the
  skin's strips, the maps from (ν, q̇) to each strip's flow and pitch rate and from its force
  components to the generalized forces, and the skin's added-mass slope are fixed at one q and
  reused while q repeats (Heun's stage and the end of its step share the fins' row); the
  power is the generalized forces' on (ν, q̇) (a virtual-work identity);
- the tip plate's flow is affine in its deflection's cos φ and sin φ with coefficients fixed
  by its twist, so each secant step of the plate's bending costs the kernel and a few products;
  the first pass (the plates flat) and the skins' strips go through the kernel together.
"""

from __future__ import annotations

import math
import threading
from types import SimpleNamespace

import numpy as np
import pinocchio as pin

from ..dynamics import blade
from ..dynamics.hydro import Hydro, Water, _cross, plate_deflection
from .water import SIDES, FinLoads, floating_kinematics, setup_swimming_water

_CORNERS = ("O1", "E", "B", "O5")
#: A twist seen in the x-z mirror: v → M v, ω → −M ω with M = diag(1, −1, 1).
_MIRROR = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])


class BladeWater:
    """The blade-element strip model on both fins of a swimming body (the module's text).

    Args:
        robot: the :class:`~fin_kinematics.robot.Robot` (its URDF and fins' names).
        water: the fluid and the blade model's choices (default ``Water()``: blade, flexible
            tip; ``forward_speed`` must be 0: the body's own velocity is the flow).
        params: the fin's design parameters (the tip plate's planform and stiffness).
    """

    def __init__(self, robot, water: Water | None = None, params: dict | None = None):
        water = water or Water()
        setup_swimming_water(self, robot, water, params, "blade",
                             "BladeWater is the blade-element model ('blade'); StripWater the "
                             "normal-force one")
        m = self.floating_model
        d = m.createData()
        pin.framesForwardKinematics(m, d, pin.neutral(m))
        self.frames, self.hydro = {}, {}
        for side, fin in robot.fins.items():
            pre = fin.prefix
            fr = {"tip": m.getFrameId(pre + "compliant_3"), "E": m.getFrameId(pre + "theta_2"),
                  "B": m.getFrameId(fin.ball.frame_n), "O1": m.getFrameId(pre + "theta_1"),
                  "O5": m.getFrameId(pre + "theta_5")}
            tip = d.oMf[fr["tip"]].actInv(d.oMf[m.getFrameId(pre + "fin_tip")])
            self.frames[side] = fr
            self.hydro[side] = Hydro(m, fr, self.params, water,
                                     side=math.copysign(1.0, tip.translation[1]))
        self.skin = water.planform == "tip+skin"

        # -- constant per run, for the fast path (:meth:`loads`) --------------------------------
        # the tip plate: the canonical (side > 0) fin's strips; the other fin's twist,
        # acceleration and Jacobian rows are mirrored into it (_MIRROR, its own inverse)
        self._tip_ids = [self.frames[s]["tip"] for s in SIDES]
        self._skin_ids = [self.frames[s][n] for s in SIDES for n in _CORNERS]
        self._flip = np.array([_MIRROR if self.hydro[s].side < 0 else np.ones(6) for s in SIDES])
        canon = self.hydro[SIDES[0]] if self.hydro[SIDES[0]].side > 0 else self.hydro[SIDES[1]]
        self._canon = canon
        S = water.strips
        lx, ly, hc = canon.strip_le[:, 0], canon.strip_le[:, 1], 0.5 * canon.strip_chord
        # (A, B, k) per strip from the tip's twist (v, ω): A = v_x − ω_z y_le,
        # B = v_z + ω_x y_le − ω_y x_le, k = ω_y c/2 (see :meth:`_tip_loads`)
        T = np.zeros((3, S, 6))
        T[0, :, 0], T[0, :, 5] = 1.0, -ly
        T[1, :, 2], T[1, :, 3], T[1, :, 4] = 1.0, ly, -lx
        T[2, :, 4] = hc
        self._tip_T = T.reshape(3 * S, 6)
        # a strip's wrench about the origin from (F_x, F_z, c × its normal force's chordwise
        # moment fraction): (ΣF_x, 0, ΣF_z, Σ y_le F_z, Σ(c x F_n − x_le F_z), −Σ y_le F_x)
        C = np.zeros((3, S, 6))
        C[0, :, 0], C[0, :, 5] = 1.0, -ly
        C[1, :, 2], C[1, :, 3], C[1, :, 4] = 1.0, ly, -lx
        C[2, :, 4] = canon.strip_chord
        self._tip_C = C.reshape(3 * S, 6)
        # (n̂, p × n̂) of a strip's mid-chord p at deflection φ: cos φ G_c + sin φ G_s + G_1
        self._tip_G = np.zeros((3, S, 6))
        self._tip_G[0, :, 2], self._tip_G[0, :, 3], self._tip_G[0, :, 4] = 1.0, ly, -lx
        self._tip_G[1, :, 0], self._tip_G[1, :, 5] = -1.0, ly
        self._tip_G[2, :, 4] = hc
        self._kernel_args = dict(
            density=water.density, slope=canon.slope, aspect_ratio=canon.aspect_ratio,
            c_n90=water.c_n, c_d0=water.c_d0, stall_angle=water.stall_angle,
            stall_width=water.stall_width, lift_scale=water.lift_scale, c_rot=water.c_rot)
        # the skin's strips, as weights on the corners (O1, E, B, O5): a strip's chord
        # te − le = (1 − u)(O5 − O1) + u (B − E), the skin's span ½ (E − O1) + ½ (B − O5)
        u = (np.arange(S) + 0.5) / S
        self._w_chord = np.column_stack([-(1 - u), -u, u, 1 - u])
        self._w_span = np.array([-0.5, 0.5, 0.5, -0.5])
        mid = 0.5 * np.column_stack([1 - u, u, u, 1 - u])
        z = np.zeros(S)
        front, back = np.column_stack([1 - u, u, z, z]), np.column_stack([z, z, u, 1 - u])
        # (S, 4) each, for the rows of _geometry's maps: the mid-chord (half the leading and
        # trailing edges' points) for w_n, w_c (W = −v_mid), the edges' difference for the
        # pitch rate, and a force's shares at the leading side (1 − x: along ê_c, n̂) and at
        # the trailing side (x: along ê_c, n̂)
        self._skin_w = np.stack([-mid, -mid, np.column_stack([1 - u, u, -u, -(1 - u)]),
                                 front, front, back, back])[None, :, :, :, None]
        self._cache = threading.local()
        self._ones, self._flat = np.ones((2, S)), np.zeros((2, S))
        self._ones.flags.writeable = self._flat.flags.writeable = False

    @property
    def data(self) -> pin.Data:
        return self._data.get()

    def loads(self, q, v, a, body_velocity, body_acceleration) -> dict[str, FinLoads]:
        """Both fins' loads (see :class:`~fin_kinematics.swim.water.FinWater`): the fast path,
        the same equations as :meth:`reference_loads` written on each strip's components in its
        own axes (ê_c, n̂), both fins and all strips in one batch, and what depends on the fins'
        configuration alone taken from :meth:`_geometry`."""
        m, d = floating_kinematics(self, q, v, a, body_velocity, body_acceleration)
        geo = self._geometry(m, d, q)
        vel = np.concatenate([np.asarray(body_velocity, dtype=float), v])
        S = self.water.strips
        x = geo.inputs @ vel  # (2, 6 + 3S [+ 3S]): tip twist, its (A, B, k), the skin's flow
        tw, A, B, k = x[:, :6], x[:, 6:6 + S], x[:, 6 + S:6 + 2 * S], x[:, 6 + 2 * S:6 + 3 * S]
        # the first pass, both fins' tip plates flat (φ = 0: w_n = −B − k, w_c = A) and their
        # skins' strips in one batch
        wn, wc, omega_p = -B - k, A, -tw[:, 4:5] * self._ones  # about ŝ = −ŷ
        if self.skin:
            wn, wc, omega_p = (np.concatenate([t, x[:, 6 + i * S:6 + (i + 1) * S]], axis=1)
                               for i, t in ((3, wn), (4, wc), (5, omega_p)))
        first = blade.strip_components(wn, wc, np.sqrt(wn * wn + wc * wc), geo.chord,
                                       geo.area, omega_p, **self._kernel_args)[:3]
        Q, M = self._tip_loads(m, d, geo, tw, A, B, k, [f[:, :S] for f in first])
        if self.skin:
            Qs, Ms = self._skin_loads(m, d, geo, wc[:, S:], omega_p[:, S:],
                                      *(f[:, S:] for f in first))
            Q, M = Q + Qs, M + Ms
        power = Q @ vel
        return {side: FinLoads(Q[i, 6:], Q[i, :6], float(power[i]), M[i, :6], M[i, 6:])
                for i, side in enumerate(SIDES)}

    def reference_loads(self, q, v, a, body_velocity, body_acceleration
                        ) -> dict[str, FinLoads]:
        """:meth:`loads` the straightforward way: each force of each strip as a vector at its
        point, through :meth:`Hydro._tip_blade <fin_kinematics.dynamics.hydro.Hydro>` and
        :func:`~fin_kinematics.dynamics.blade.strip_forces`, and every velocity from
        Pinocchio (the check of the fast path)."""
        m, d = floating_kinematics(self, q, v, a, body_velocity, body_acceleration)
        tips = self._tips(m, d)
        skins = self._skins(m, d) if self.skin else None
        return {side: self._fin(m, d, i, side, tips[side], skins) for i, side in enumerate(SIDES)}

    # -- the fast path ----------------------------------------------------------------------------
    def _geometry(self, m, d, q) -> SimpleNamespace:
        """What the loads take from the fins' configuration q alone, as linear maps of the
        velocity (ν, q̇): with the body's pose taken as the world, every frame's placement and
        Jacobian depends on q only, and every velocity is J (ν, q̇). So a strip's flow
        components, pitch rate and mid-chord's normal acceleration weights, its forces' maps to
        the generalized forces, and the skin's added-mass slope are fixed at one q. Kept for
        the last q of the calling thread: each step's end is evaluated twice at the same q
        (Heun's stage and the step's end), and the second evaluation reuses them exactly."""
        c = self._cache
        if getattr(c, "q", None) is not None and np.array_equal(c.q, q):
            return c.geo
        LOCAL, LWA = pin.LOCAL, pin.LOCAL_WORLD_ALIGNED
        Jt = np.array([pin.getFrameJacobian(m, d, i, LOCAL) for i in self._tip_ids])
        Jt *= self._flip[:, :, None]
        S = self.water.strips
        # the tip's twist (6 rows) and its strips' (A, B, k) (3 S rows) from (ν, q̇)
        canon = self._canon
        geo = SimpleNamespace(Jt=Jt, inputs=np.concatenate([Jt, self._tip_T @ Jt], axis=1),
                              tip_out=self._tip_C @ Jt,
                              chord=np.broadcast_to(canon.strip_chord, (2, S)),
                              area=np.broadcast_to(canon.strip_area, (2, S)))
        if self.skin:
            P = np.array([d.oMf[i].translation for i in self._skin_ids]).reshape(2, 4, 3)
            J = np.array([pin.getFrameJacobian(m, d, i, LWA)[:3] for i in self._skin_ids])
            chord_v = self._w_chord @ P  # te − le
            chord = np.sqrt((chord_v * chord_v).sum(-1))
            ec = chord_v / chord[..., None]
            cr = _cross((self._w_span @ P)[:, None], chord_v)
            norm = np.sqrt((cr * cr).sum(-1))
            nn = cr / norm[..., None]
            area = norm / S
            ma = self.water.density * 0.25 * math.pi * chord * area  # ρ π c²/4 × width
            # per strip and corner (O1, E, B, O5) a weight times one of the strip's unit
            # vectors (n̂, ê_c, n̂; ê_c, n̂, ê_c, n̂) give the maps' rows in one product with J
            vec = np.stack([nn, ec, nn, ec, nn, ec, nn], axis=1)[:, :, :, None, :]
            w = (self._skin_w * vec).reshape(2, 7 * S, 12)
            rows = w @ J.reshape(2, 12, m.nv)
            rows[:, 2 * S:3 * S] /= chord[..., None]
            geo.inputs = np.concatenate([geo.inputs, rows[:, :3 * S]], axis=1)
            geo.skin_out = rows[:, 3 * S:]
            geo.skin_a = -w[:, :S]  # the mid-chord's n̂ᵀ on the corners' accelerations
            g = -rows[:, :S]  # the mid-chord's n̂ᵀ J
            geo.chord = np.concatenate([geo.chord, chord], axis=1)
            geo.area = np.concatenate([geo.area, area], axis=1)
            geo.skin_ma = ma
            geo.skin_M = (np.matmul((g * ma[..., None]).transpose(0, 2, 1), g[:, :, :6])
                          if self.water.added_mass else np.zeros((2, m.nv, 6)))
        c.q, c.geo = np.array(q, dtype=float), geo
        return geo

    def _tip_loads(self, m, d, geo, tw, A, B, k, flat):
        """Both tip plates' generalized forces (2, nv) and added-mass slopes (2, nv, 6), in the
        canonical plate's axes (the other one mirrored, as in :meth:`_tips`). A strip at
        deflection φ has ê_c = (−cos φ, 0, −sin φ), n̂ = (−sin φ, 0, cos φ), ŝ = −ŷ in
        ``compliant_3``'s frame, and its mid-chord p = le + ½ c ê_c moves with
        v = v₀ + ω × p; the water's velocity W = −v in its chord plane (the ŝ part dropped)
        then has the components w_c = A cos φ + B sin φ and w_n = A sin φ − B cos φ − k, with
        A = v₀ₓ − ω_z y_le, B = v₀_z + ω_x y_le − ω_y x_le and k = ω_y c/2 (x_le, y_le: the
        leading edge; z_le = 0), fixed through the deflection's iteration. Every force lies in
        the x-z plane: a strip's wrench about the origin is (F, le × F + c x F_n ŷ) for a force
        F = F_c ê_c + F_n n̂ at chord fraction x (ê_c × n̂ = ŷ). ``tw``: the twists (2, 6) [m/s,
        rad/s]; ``flat``: the strips' (F_c, F_n, x) at φ = 0."""
        LOCAL, wat, canon = pin.LOCAL, self.water, self._canon
        S = wat.strips
        lx, ly, c = canon.strip_le[:, 0], canon.strip_le[:, 1], canon.strip_chord
        area = canon.strip_area
        omega_p = -tw[:, 4:5]  # about ŝ = −ŷ
        args = self._kernel_args

        def at(phi):
            cp, sp = np.cos(phi), np.sin(phi)
            wn, wc = A * sp - B * cp - k, A * cp + B * sp
            f_c, f_n, x, _ = blade.strip_components(wn, wc, np.sqrt(wn * wn + wc * wc), c,
                                                    area, omega_p, **args)
            return f_c, f_n, x, cp, sp, wc

        phi = self._flat  # φ = 0 (cos φ = 1, sin φ = 0)
        st = (*flat, self._ones, phi, A)  # at(0)
        if canon.flexible:
            phi, st = plate_deflection(at, lambda st: -st[2] * c * st[1],
                                       canon.strip_stiffness[None], phi, wat.plate_modulus,
                                       state=st)
        f_c, f_n, x, cp, sp, wc = st
        normal, arm = f_n, x * f_n  # the normal force and its chordwise moment / c
        M = np.zeros((2, m.nv, 6))
        if wat.added_mass:
            ac = np.array([pin.getFrameClassicalAcceleration(m, d, i, LOCAL).vector
                           for i in self._tip_ids])
            ac *= self._flip
            Gc, Gs, G1 = self._tip_G
            G = cp[..., None] * Gc + sp[..., None] * Gs + G1  # (n̂, p × n̂), (2, S, 6)
            # the mid-chord's acceleration a₀ + α × p + ω × (ω × p) along n̂:
            # G·(a₀, α) + (n̂·ω)(ω·p) − (n̂·p)|ω|², with n̂·p = −x_le sin φ
            om = tw[:, 3:]
            omx, omy, omz = om[:, 0:1], om[:, 1:2], om[:, 2:3]
            hc = 0.5 * c
            a_n = ((G @ ac[..., None])[..., 0]
                   + (omz * cp - omx * sp) * (omx * (lx - hc * cp) + omy * ly - omz * hc * sp)
                   + (om * om).sum(1)[:, None] * lx * sp)
            ma = wat.density * canon.strip_mass
            f_in = -ma * a_n
            f_cv = ma * omega_p * wc
            normal = normal + f_in + f_cv
            arm = arm + 0.5 * f_in + (0.25 + 0.5 * (wc >= 0.0)) * f_cv  # ¾ from the front
            # the inertial part's slope: Σ m_a g gᵀ, g = Jᵀ (n̂, p × n̂)
            K = (G * ma[:, None]).transpose(0, 2, 1) @ G
            M = np.matmul(geo.Jt.transpose(0, 2, 1), K @ geo.Jt[:, :, :6])
        comp = np.concatenate([-(f_c * cp + normal * sp), normal * cp - f_c * sp, arm], axis=1)
        return (comp[:, None] @ geo.tip_out)[:, 0], M

    def _skin_loads(self, m, d, geo, wc, omega_p, f_c, f_n, x):
        """Both skins' generalized forces (2, nv) and added-mass slopes (2, nv, 6), as
        :meth:`_skins`, from their strips' w_c, pitch rates and circulatory (F_c, F_n, x)
        (:meth:`loads`: a strip's flow components and pitch rate are one product of
        :meth:`_geometry`'s maps with (ν, q̇)). A strip's forces lie along its ê_c and n̂, the
        part at chord fraction x going (1 − x) to its leading corners and x to its trailing
        ones, so the generalized forces are one product of the four components (leading and
        trailing side, along ê_c and n̂) with their maps."""
        LWA, wat = pin.LOCAL_WORLD_ALIGNED, self.water
        back_c, back_n = x * f_c, x * f_n  # the trailing side's shares
        front_n = f_n - back_n
        if wat.added_mass:
            acc = np.array([pin.getFrameClassicalAcceleration(m, d, i, LWA).linear
                            for i in self._skin_ids]).reshape(2, 12, 1)
            ma = geo.skin_ma
            f_in = -ma * (geo.skin_a @ acc)[..., 0]
            f_cv = ma * omega_p * wc
            x_cv = np.where(wc >= 0.0, 0.75, 0.25)
            back_n = back_n + 0.5 * f_in + x_cv * f_cv
            front_n = front_n + 0.5 * f_in + (1 - x_cv) * f_cv
        comp = np.concatenate([f_c - back_c, front_n, back_c, back_n], axis=1)  # (2, 4S)
        return (comp[:, None] @ geo.skin_out)[:, 0], geo.skin_M

    # -- the reference path -----------------------------------------------------------------------

    def _tips(self, m, d):
        """Both tip plates' strips at once: the left fin's :meth:`Hydro._tip_blade` on two
        samples, the left plate's and the right one's seen in a mirror (y → −y in
        ``compliant_3``: a velocity v → M v, an angular one ω → −M ω, M = diag(1, −1, 1)),
        since the right plate is the left one mirrored. Per side: (J, [(F, p)], phi) in
        ``compliant_3``'s frame."""
        LOCAL = pin.LOCAL
        ids = [self.frames[s]["tip"] for s in SIDES]
        sign = [self.hydro[s].side for s in SIDES]
        tw, ac = [], []
        for fid, sg in zip(ids, sign):
            t = pin.getFrameVelocity(m, d, fid, LOCAL).vector
            c = pin.getFrameClassicalAcceleration(m, d, fid, LOCAL).vector
            if sg < 0:
                t, c = t * _MIRROR, c * _MIRROR
            tw.append(t)
            ac.append(c)
        k = SimpleNamespace(tip_R=np.stack([d.oMf[i].rotation for i in ids]),
                            tip_v=np.stack(tw), tip_a=np.stack(ac))
        left = self.hydro[SIDES[0]] if sign[0] > 0 else self.hydro[SIDES[1]]
        forces, _, phi = left._tip_blade(k)
        out = {}
        for i, (side, fid, sg) in enumerate(zip(SIDES, ids, sign)):
            flip = _MIRROR[:3] if sg < 0 else np.ones(3)
            out[side] = (pin.getFrameJacobian(m, d, fid, LOCAL),
                         [(F[i] * flip, p[i] * flip) for F, p in forces], phi[i], flip)
        return out

    def _fin(self, m, d, i, side, tip, skins) -> FinLoads:
        hyd, wat = self.hydro[side], self.water
        J, forces, phi, flip = tip
        f = sum(F.sum(0) for F, _ in forces)
        mom = sum(_cross(p, F).sum(0) for F, p in forces)
        Q = J.T @ np.concatenate([f, mom])
        tw = pin.getFrameVelocity(m, d, self.frames[side]["tip"], pin.LOCAL).vector
        v0, om = tw[:3], tw[3:]
        power = float(sum(np.einsum("sk,sk->", F, v0 + _cross(om, p)) for F, p in forces))
        nv = m.nv
        Madd = np.zeros((nv, 6))
        if wat.added_mass:
            # the inertial part's slope: −m_a g g[:6]ᵀ, g = Jᵀ (n̂, p_mid × n̂) (compliant_3's frame)
            cp, sp = np.cos(phi)[:, None], np.sin(phi)[:, None]
            ec = cp * np.array([-1.0, 0.0, 0.0]) - sp * np.array([0.0, 0.0, 1.0])
            nn = cp * np.array([0.0, 0.0, 1.0]) + sp * np.array([-1.0, 0.0, 0.0])
            pm = hyd.strip_le + 0.5 * hyd.strip_chord[:, None] * ec
            g = np.concatenate([nn, _cross(pm, nn)], axis=1) @ J
            Madd += (g * (wat.density * hyd.strip_mass)[:, None]).T @ g[:, :6]
        if skins is not None:
            Q, power, Madd = Q + skins[0][i], power + float(skins[1][i]), Madd + skins[2][i]
        return FinLoads(Q[6:], Q[:6], power, Madd[:6], Madd[6:])

    def _skins(self, m, d):
        """Both skins at once (leading axis: the sides of :data:`SIDES`): their generalized
        forces (2, nv), powers (2,) [W] and added-mass slopes (2, nv, 6)."""
        wat = self.water
        LWA = pin.LOCAL_WORLD_ALIGNED
        ids = [[self.frames[side][n] for n in _CORNERS] for side in SIDES]
        P = np.array([[d.oMf[i].translation for i in row] for row in ids])       # (2, 4, 3)
        V = np.array([[pin.getFrameVelocity(m, d, i, LWA).linear for i in row] for row in ids])
        A = np.array([[pin.getFrameClassicalAcceleration(m, d, i, LWA).linear for i in row]
                      for row in ids])
        J = np.array([[pin.getFrameJacobian(m, d, i, LWA)[:3] for i in row] for row in ids])
        o1, e, b, o5 = (P[:, None, j] for j in range(4))                         # (2, 1, 3)
        v1, vE, vB, v5 = (V[:, None, j] for j in range(4))
        u = ((np.arange(wat.strips) + 0.5) / wat.strips)[None, :, None]           # (1, S, 1)
        le, te = (1 - u) * o1 + u * e, (1 - u) * o5 + u * b
        chord_v = te - le
        chord = np.sqrt((chord_v * chord_v).sum(-1))
        ec = chord_v / chord[..., None]
        pu = 0.5 * (e - o1) + 0.5 * (b - o5)
        cr = _cross(np.broadcast_to(pu, chord_v.shape), chord_v)
        norm = np.sqrt((cr * cr).sum(-1))
        nn = cr / norm[..., None]
        area = norm / wat.strips
        s = _cross(nn, ec)
        v_le, v_te = (1 - u) * v1 + u * vE, (1 - u) * v5 + u * vB
        omega_p = ((v_le - v_te) * nn).sum(-1) / chord
        flow = -0.5 * (v_le + v_te)
        hyd = self.hydro[SIDES[0]]  # the kernel's constants are the same on both fins
        Fs, x_cp, _ = hyd._kernel(flow, ec, nn, s, chord, area, omega_p)
        forces = [(Fs, x_cp)]
        ma = np.zeros_like(chord)
        if wat.added_mass:
            a1, aE, aB, a5 = (A[:, None, j] for j in range(4))
            a_mid = 0.5 * ((1 - u) * a1 + u * aE + (1 - u) * a5 + u * aB)
            ma = wat.density * 0.25 * math.pi * chord * area  # ρ π c²/4 × width
            forces += blade.added_mass_forces(flow, ec, nn, (a_mid * nn).sum(-1), omega_p, ma)
        uu = u[..., 0]                                                            # (1, S)
        fc = np.zeros((2, 4, 3))  # the force on each corner O1, E, B, O5
        for F, x in forces:
            for j, w in enumerate(((1 - uu) * (1 - x), uu * (1 - x), uu * x, (1 - uu) * x)):
                fc[:, j] += np.einsum("ns,nsk->nk", w, F)
        Q = np.einsum("njkv,njk->nv", J, fc)
        power = np.einsum("njk,njk->n", V, fc)
        # the mid-chord's normal Jacobian g = ½ Σ_c w_c J_cᵀ n̂ (the inertial part acts there)
        w1 = (1 - uu)[..., None] * nn                                             # (2, S, 3)
        wu = uu[..., None] * nn
        g = 0.5 * (np.einsum("nsk,nkv->nsv", w1, J[:, 0] + J[:, 3])
                   + np.einsum("nsk,nkv->nsv", wu, J[:, 1] + J[:, 2]))
        M = np.einsum("nsv,ns,nsw->nvw", g, ma, g[:, :, :6])
        return Q, power, M
