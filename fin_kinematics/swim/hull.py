"""The manta's hull in the water: added mass, quadratic drag, weight and buoyancy (SI).

Frames: the body frame is ``base_link`` (the hull's centre, x forward, y to the left fin, z up);
the body's twist ν = (V, Ω) [m/s, rad/s] and its rate ν̇ are in body axes (Pinocchio's free-flyer
velocity and acceleration, LOCAL). The hull is the box L × W × H of ``urdf/fin_parameters.xacro``
(``body_half_length``, ``body_half_width``, ``body_half_height``).

- **Added mass**: the hull is read as the ellipsoid with the box's semi-axes a = L/2, b = W/2,
  c = H/2. Lamb's coefficients (H. Lamb, *Hydrodynamics*, 6th ed., 1932, §114-115; J. N. Newman,
  *Marine Hydrodynamics*, 1977, §4.15; A. I. Korotkin, *Added Masses of Ship Structures*, 2009,
  ch. 2) are

  .. math::  α_0 = abc \\int_0^∞ \\frac{dλ}{(a^2+λ)\\,Δ}, \\quad
             Δ = \\sqrt{(a^2+λ)(b^2+λ)(c^2+λ)}

  (β₀, γ₀ likewise with b², c²), m₁₁ = α₀/(2 − α₀) ρV, and for rotation about x
  m₄₄ = ρV/5 · (b² − c²)² (γ₀ − β₀) / (2(b² − c²) + (b² + c²)(β₀ − γ₀)) (cyclic for y, z),
  V = 4/3 π abc. Limits that test it: a sphere gives ½ ρV; a circular disc (c → 0) gives
  8/3 ρ a³ broadside and 16/45 ρ a⁵ about a diameter. The fluid's force on the body is
  Kirchhoff's, −(M_A ν̇ + C_A(ν) ν): −(Ṗ + Ω × P) and −(L̇ + Ω × L + V × P), P = M_A,lin V,
  L = M_A,ang Ω (T. I. Fossen, *Handbook of Marine Craft Hydrodynamics*, 2011, §6.3); its power
  is −d/dt(½ νᵀ M_A ν).
- **Drag**: quadratic per axis, F_i = −½ ρ C_D,i A_i |V_i| V_i with the box's projected areas;
  C_D = 1.05 face-on along x and y (a cube, S. F. Hoerner, *Fluid-Dynamic Drag*, 1965, ch. 3)
  and the flat plate's :data:`~fin_kinematics.dynamics.hydro.C_N` = 1.28 broadside (z, the
  same source). Rotation by strip theory on the faces that move broadside: M_i = −½ ρ C_D
  (∫|r|³ dA) |Ω_i| Ω_i, so for a face of width w across the axis and length ℓ along it
  ∫|r|³ dA = w ℓ⁴/32.
- **Weight and buoyancy**: each fin is taken as neutrally buoyant (as the fin's own dynamics do
  in water); the hull, ballasted, weighs m g at its centre of mass (base_link's origin) and
  displaces B = m g + ``buoyancy_excess`` at its centre of buoyancy, ``buoyancy_offset`` above
  it along body z. B above G makes pitch and roll stable (righting moment B · h · sin of the
  tilt); h = 0 with no excess is neutral and indifferent.

Limits: the ellipsoid stands for the box in the added mass; the drag is quasi-steady, per axis,
uncoupled, with no lift on the hull and no interaction between the hull and the fins' water.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..dynamics.hydro import C_N, FRESH_WATER
from ..errors import FinValueError
from ..validation import finite_number, positive_number

#: Standard gravity [m/s²].
GRAVITY = 9.80665
#: Face-on drag coefficient of a bluff box (a cube: Hoerner 1965, ch. 3).
C_D_BOX = 1.05
#: Centre of buoyancy above the centre of mass by default [m]: a small ballast offset.
BUOYANCY_OFFSET = 0.02

_GL_X, _GL_W = np.polynomial.legendre.leggauss(200)


def _lamb_integrals(a: float, b: float, c: float) -> tuple[float, float, float]:
    """(α₀, β₀, γ₀) of the ellipsoid (a, b, c): Gauss-Legendre quadrature in s ∈ [0, 1) with
    λ = a_max² (s/(1 − s))² (smooth at λ = 0 for the larger axes; the integrand decays as
    λ^(-5/2)); the smallest axis's from the identity α₀ + β₀ + γ₀ = 2 (Lamb 1932, §114), which
    keeps a thin disc's accurate."""
    s = 0.5 * (_GL_X + 1.0)
    ws = 0.5 * _GL_W
    scale = max(a, b, c) ** 2
    lam = scale * (s / (1.0 - s)) ** 2
    dlam = scale * 2.0 * s / (1.0 - s) ** 3
    delta = np.sqrt((a * a + lam) * (b * b + lam) * (c * c + lam))
    axes = (a, b, c)
    smallest = int(np.argmin(axes))
    out = [0.0, 0.0, 0.0]
    for i, x in enumerate(axes):
        if i != smallest:
            out[i] = float(a * b * c * np.sum(ws * dlam / ((x * x + lam) * delta)))
    out[smallest] = 2.0 - sum(out)
    return tuple(out)


def _cross3(a, b) -> np.ndarray:
    """a × b of two 3-vectors (np.cross costs more at this size)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def ellipsoid_added_mass(a: float, b: float, c: float, density: float = FRESH_WATER
                         ) -> np.ndarray:
    """The added-mass diagonal (m₁₁, m₂₂, m₃₃ [kg], m₄₄, m₅₅, m₆₆ [kg m²]) of the ellipsoid with
    semi-axes a, b, c [m] along x, y, z (Lamb 1932, §114-115; see the module's text)."""
    for n, x in (("a", a), ("b", b), ("c", c)):
        positive_number(n, x, "m")
    al, be, ga = _lamb_integrals(a, b, c)
    vol = 4.0 / 3.0 * math.pi * a * b * c
    rv = density * vol
    lin = [x / (2.0 - x) * rv for x in (al, be, ga)]

    def rot(p2, q2, p0, q0):  # rotation about the axis normal to (p, q); p0, q0 their integrals
        d = p2 - q2
        den = 2.0 * d + (p2 + q2) * (p0 - q0)
        if abs(d) < 1e-15 or den == 0.0:
            return 0.0
        return rv / 5.0 * d * d * (q0 - p0) / den

    return np.array(lin + [rot(b * b, c * c, be, ga), rot(c * c, a * a, ga, al),
                           rot(a * a, b * b, al, be)])


@dataclass(frozen=True)
class Hull:
    """The hull as the water sees it (SI; see the module's text).

    Attributes:
        half_length, half_width, half_height: the box's half sizes [m].
        mass: the hull with what it carries [kg] (its inertia is the URDF's).
        density: the water's ρ [kg/m³].
        buoyancy_offset: the centre of buoyancy above the centre of mass, body z [m].
        buoyancy_excess: buoyancy beyond the hull's weight [N] (0: neutral).
        c_d: the drag coefficients along body x, y, z.
        added_mass: include the ellipsoid's added mass.
    """

    half_length: float
    half_width: float
    half_height: float
    mass: float
    density: float = FRESH_WATER
    buoyancy_offset: float = BUOYANCY_OFFSET
    buoyancy_excess: float = 0.0
    c_d: tuple[float, float, float] = (C_D_BOX, C_D_BOX, C_N)
    added_mass: bool = True
    _coeff: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self):
        for n in ("half_length", "half_width", "half_height", "mass", "density"):
            positive_number(n, getattr(self, n), "SI")
        finite_number("buoyancy_offset", self.buoyancy_offset, "m")
        finite_number("buoyancy_excess", self.buoyancy_excess, "N")
        if len(self.c_d) != 3:
            raise FinValueError(f"c_d = {self.c_d!r} must be three coefficients (x, y, z)")
        for i, x in enumerate(self.c_d):
            if not (isinstance(x, (int, float)) and math.isfinite(x) and x >= 0.0):
                raise FinValueError(f"c_d[{i}] = {x!r} must be a finite number >= 0")
        L, W, H = 2 * self.half_length, 2 * self.half_width, 2 * self.half_height
        cx, cy, cz = self.c_d
        half_rho = 0.5 * self.density
        self._coeff["drag"] = half_rho * np.array([cx * W * H, cy * L * H, cz * L * W])
        # ∫|r|³ dA = w l⁴ / 32 of each face moving broadside: roll (x) top and bottom across y,
        # pitch (y) top and bottom along x, yaw (z) the sides along x and the ends across y
        self._coeff["spin"] = half_rho * np.array([
            cz * L * W ** 4 / 32.0, cz * W * L ** 4 / 32.0,
            cy * H * L ** 4 / 32.0 + cx * H * W ** 4 / 32.0])
        self._coeff["added"] = (ellipsoid_added_mass(self.half_length, self.half_width,
                                                     self.half_height, self.density)
                                if self.added_mass else np.zeros(6))
        # what the per-step methods use: −(drag, spin) as one array, the added mass as floats
        # (a swimming run calls them at every step: 6-vectors cost less as Python floats)
        self._coeff["drag6"] = -np.concatenate([self._coeff["drag"], self._coeff["spin"]])
        self._coeff["added_f"] = self._coeff["added"].tolist()

    @classmethod
    def from_parameters(cls, params: dict[str, float], **kwargs) -> "Hull":
        """The hull of the design parameters (``body_half_*``, ``body_mass``)."""
        return cls(params["body_half_length"], params["body_half_width"],
                   params["body_half_height"], params["body_mass"], **kwargs)

    def with_(self, **changes) -> "Hull":
        return replace(self, **changes)

    @property
    def added_mass_matrix(self) -> np.ndarray:
        """M_A (6, 6): the ellipsoid's added mass, diagonal in body axes."""
        if "matrix" not in self._coeff:
            self._coeff["matrix"] = np.diag(self._coeff["added"])
        return self._coeff["matrix"]

    @property
    def weight(self) -> float:
        """m g [N]."""
        return self.mass * GRAVITY

    @property
    def buoyancy(self) -> float:
        """B = m g + excess [N]."""
        return self.weight + self.buoyancy_excess

    def drag(self, nu: np.ndarray) -> np.ndarray:
        """The quadratic drag wrench (force, moment about the hull's centre), body axes."""
        nu = np.asarray(nu, dtype=float)
        return self._coeff["drag6"] * np.abs(nu) * nu

    def added_mass_coriolis(self, nu: np.ndarray) -> np.ndarray:
        """C_A(ν) ν (6,): Kirchhoff's velocity terms of the added mass (the fluid's wrench is
        −M_A ν̇ − C_A(ν) ν)."""
        m1, m2, m3, m4, m5, m6 = self._coeff["added_f"]
        u, v, w, p, q, r = np.asarray(nu, dtype=float).tolist()
        P1, P2, P3, L1, L2, L3 = m1 * u, m2 * v, m3 * w, m4 * p, m5 * q, m6 * r
        # Ω × P, Ω × L + V × P
        return np.array([q * P3 - r * P2, r * P1 - p * P3, p * P2 - q * P1,
                         (q * L3 - r * L2) + (v * P3 - w * P2),
                         (r * L1 - p * L3) + (w * P1 - u * P3),
                         (p * L2 - q * L1) + (u * P2 - v * P1)])

    def added_mass_energy(self, nu: np.ndarray) -> float:
        """½ νᵀ M_A ν [J]: the kinetic energy the hull gives the water."""
        return 0.5 * sum(m * x * x for m, x in zip(self._coeff["added_f"],
                                                   np.asarray(nu, dtype=float).tolist()))

    def gravity_wrench(self, R: np.ndarray) -> np.ndarray:
        """Weight at the origin and buoyancy at (0, 0, offset) [N, N m], body axes, for the body's
        orientation R (body to world)."""
        ux, uy, uz = np.asarray(R, dtype=float)[2].tolist()  # world z in body axes: R^T e_z
        e, B, h = self.buoyancy - self.weight, self.buoyancy, self.buoyancy_offset
        # r_B × B up with r_B = (0, 0, h)
        return np.array([e * ux, e * uy, e * uz, -(h * (B * uy)), h * (B * ux), 0.0])

    def potential(self, p: np.ndarray, R: np.ndarray) -> float:
        """W z_G − B z_B [J] at the body's position p and orientation R (world)."""
        z_b = p[2] + R[2, 2] * self.buoyancy_offset
        return self.weight * p[2] - self.buoyancy * z_b
