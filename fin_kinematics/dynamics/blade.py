"""The blade-element loads of flat-plate strips: translational and rotational circulation, the
leading edge's attached / separated blend, and added mass (quasi-steady, SI).

A strip is a flat plate of chord c and area A with unit chord vector ê_c (leading edge to
trailing edge), unit normal n̂ and spanwise axis ŝ = n̂ × ê_c. W is the water's velocity relative
to the strip's mid-chord point (for a body swimming at U along +x, W = −(v + U x̂)), taken in the
chord plane (its spanwise part removed): V = |W|, and the angle of attack α follows from

.. math::  \\sin α = W·n̂ / V, \\qquad \\cos α = W·ê_c / V

(α > 0: the water meets the lower face, the force pushes along +n̂; |α| > 90°: the flow comes
from the trailing edge). The translational force is

.. math::  F_t = ½ ρ A V^2 (C_L \\hat L + C_D \\hat W), \\qquad
           \\hat L = −\\sin α\\,ê_c + \\cos α\\,n̂

with, for σ(α) the share of separated flow,

.. math::  C_L = (1−σ)\\,½ a \\sin 2α + σ\\,C_{N90} \\sin α \\cos α, \\qquad
           C_D = (1−σ)\\,\\frac{C_{L,att}^2}{π\\,AR} + σ\\,C_{N90} \\sin^2 α,

plus the profile drag, skin friction along the chord: ½ ρ A V² C_D0 cos α ê_c (the chordwise
flow's; none on a plate broadside to the flow, whose C_N90 holds all its drag).

**The leading edge.** Below the stall angle the flow stays attached and the leading edge's
suction holds: the circulatory force is perpendicular to the flow (lift ½ a sin 2α, the
thin-airfoil slope; plus the finite wing's induced drag). Above it the flow separates at the
sharp edge, the suction is lost and the plate carries a normal force only, C_N90 sin α (the
separated terms above add up to C_N90 sin α n̂). The two are blended by a logistic weight in the
angle between the flow and the chord line, α_e = arcsin |sin α| ∈ [0°, 90°]:
σ = 1 / (1 + exp(−(α_e − α_s) / Δα)). This is Polhamus's (1966) split of a flat plate's force
into a potential part with suction and a separated part without, taken as an either/or by α.

**Rotational circulation** (Sane & Dickinson 2002, J. Exp. Biol. 205, 1087, their eq. 4, from
thin-airfoil theory): a strip pitching nose-up at ω_p (about ŝ) carries the extra normal force
F_r = C_rot ρ (W·ê_c) c A ω_p with C_rot = π (3/4 − x̂_0), x̂_0 the chordwise point whose
velocity defines W (here the mid-chord, x̂_0 = ½, C_rot = π/4, the same from either edge, so
F_r changes sign with the chordwise flow and vanishes with it). Sane & Dickinson write the
flow's whole speed V for W·ê_c, the same at small α; the chordwise flow is what the Kutta
condition at the trailing edge sees, and it keeps the force continuous when the flow turns
normal to the plate (hovering).

**Added mass**: the 2-D flat plate's m_a = ρ π c²/4 per unit span against the rate of the
normal velocity of the water relative to the plate, d(W·n̂)/dt: the mid-chord's normal
acceleration (at the mid-chord) and, since n̂ turns at ω_p, the convective part m_a ω_p (W·ê_c),
which acts at the three-quarter chord from the edge that meets the flow (Theodorsen's 1935
non-circulatory π ρ b² U α̇). The circulatory force acts at the quarter chord from that edge
(attached) or at the mid-chord (separated), blended by σ. With these, a plate pitching about its
mid-chord has no quasi-steady damping from the pitch rate, and one pitching about its leading
edge the 2-D value 3 π ρ U b³ α̇ (b = c/2), Theodorsen's with C(k) = 1.

Coefficients and their sources (each varied in ``fin_kinematics.dynamics.thrust`` 's sensitivity
study): the lift slope a = 2π AR / (2 + √(AR² + 4)) (Helmbold 1942; 2π, the thin airfoil, as
AR → ∞); C_N90 = 1.28 (:data:`~fin_kinematics.dynamics.hydro.C_N`, Hoerner 1965 ch. 3);
C_D0 = :data:`C_D0`; α_s, Δα = :data:`STALL_ANGLE`, :data:`STALL_WIDTH`.

**The wake's lag** (optional, ``wake="theodorsen"``; Theodorsen 1935, NACA Report 496; Garrick
1936, NACA Report 567 for the thrust). The quasi-steady circulation is the one a plate would carry
after an infinitely long time at its present motion; the shed wake delays it. For a periodic run
(whole periods, uniform samples) each harmonic n of a strip's quasi-steady normal flow
w = W·n̂ and of its rotational force is multiplied by Theodorsen's function C(k_n),
k_n = n ω c / (2 U) (:func:`theodorsen`, :func:`wake_lag`); the circulatory force is then that of
the strip at the lagged incidence: W_e = W + (w_e − w) n̂ in the coefficients above, so the lift
stays perpendicular to the effective flow and the leading-edge suction goes with the square of
the lagged circulation. A 2-D plate in pure heave then carries Theodorsen's circulatory lift
2π ρ U b C(k) ḣ and Garrick's mean thrust π ρ b ω² h₀² (F² + G²) (``tests/test_wake_lag.py``).
Theodorsen's wake is planar and convected at U: at U = 0 (hovering) k → ∞ is outside it and no lag
is applied. The added mass (non-circulatory) is not lagged.

Limits: without the lag, quasi-steady (Theodorsen's C(k) lowers the attached circulatory force by
|C(k)| ∈ [0.5, 1], and the thrust of a heaving plate by F² + G² ∈ [0.25, 1], Garrick 1936); with
it, a 2-D wake per strip (no finite-span wake beyond Helmbold's slope); no
leading-edge vortex lift beyond C_N90 sin α (delayed stall, Dickinson et al. 1999, is not
modelled); no wing-wake interaction.
"""

from __future__ import annotations

import math

import numpy as np

#: Profile (skin-friction) drag of a thin flat plate at Reynolds numbers 10⁴-10⁵: Blasius's
#: laminar 1.328/√Re on each face gives 0.027 at Re = 10⁴ and 0.008 at 10⁵; 0.02 is the
#: middle (Hoerner 1965, ch. 2, flat plate in laminar flow). Insect-wing fits at Re ≈ 10²
#: (Sane & Dickinson 2001: C_D(0) ≈ 0.4) are many times this.
C_D0 = 0.02
#: Stall angle α_s of a thin flat plate at Re 10⁴-10⁵ and the blend's width Δα [rad]: plates of
#: aspect ratio 1-3 stall at about 10°-15° (Pelletier & Mueller 2000, J. Aircraft 37, 825; at
#: AR ≥ 3 near 10°); 15° with Δα = 3° keeps the blend within 10° to 20°.
STALL_ANGLE = math.radians(15.0)
STALL_WIDTH = math.radians(3.0)
#: Sane & Dickinson's (2002) rotational coefficient about the mid-chord, π (3/4 − 1/2).
C_ROT = math.pi * (0.75 - 0.5)


def lift_slope(aspect_ratio: float) -> float:
    """The finite wing's lift slope a [1/rad], Helmbold's low-aspect-ratio formula
    2π AR / (2 + √(AR² + 4)) (2π as AR → ∞, π AR / 2 as AR → 0)."""
    return 2.0 * math.pi * aspect_ratio / (2.0 + math.sqrt(aspect_ratio ** 2 + 4.0))


def separated_share(sin_alpha, stall_angle: float = STALL_ANGLE,
                    stall_width: float = STALL_WIDTH):
    """σ ∈ (0, 1): the share of separated flow at the flow-to-chord angle arcsin |sin α|."""
    ae = np.arcsin(np.minimum(np.abs(sin_alpha), 1.0))
    return 1.0 / (1.0 + np.exp((stall_angle - ae) / stall_width))


def coefficients(sin_a, cos_a, *, slope: float, aspect_ratio: float, c_n90: float,
                 c_d0: float = C_D0, stall_angle: float = STALL_ANGLE,
                 stall_width: float = STALL_WIDTH, lift_scale: float = 1.0):
    """(C_L, C_D, σ) at the angle of attack given by its sine and cosine (the module's text;
    C_D here includes the skin friction's part along the flow, C_D0 cos² α, and C_L its part
    across it, −C_D0 sin α cos α, so that C_L L̂ + C_D Ŵ is the whole force over ½ ρ A V²).
    ``lift_scale`` multiplies the attached circulation (a stand-in for the wake's lag)."""
    sig = separated_share(sin_a, stall_angle, stall_width)
    attached, separated = 1.0 - sig, sig * c_n90
    sc = sin_a * cos_a
    cl_att = (lift_scale * slope) * sc
    cl = attached * cl_att + (separated - c_d0) * sc
    cd = c_d0 * (cos_a * cos_a) + attached * (cl_att * cl_att) * (1.0 / (math.pi * aspect_ratio)) \
        + separated * (sin_a * sin_a)
    return cl, cd, sig


def theodorsen(k):
    """Theodorsen's function C(k) = F + i G = H₁⁽²⁾(k) / (H₁⁽²⁾(k) + i H₀⁽²⁾(k)) at reduced
    frequencies k = ω b / U > 0 (Theodorsen 1935), with SciPy's Hankel functions where SciPy
    is installed, else R. T. Jones's (1938, NACA Report 681) approximation
    C(k) ≈ 1 − 0.165 / (1 − 0.0455 i / k) − 0.335 / (1 − 0.3 i / k) (within 2.5 % of C at
    k ∈ [0.01, 10]).
    C(0) = 1 (steady), C(∞) = ½."""
    k = np.asarray(k, dtype=float)
    out = np.ones(k.shape, dtype=complex)
    pos = k > 0.0
    try:
        from scipy.special import hankel2
    except ImportError:  # the runtime needs no SciPy
        return np.where(pos, theodorsen_jones(np.where(pos, k, 1.0)), out)
    kk = np.where(pos, k, 1.0)
    h1, h0 = hankel2(1, kk), hankel2(0, kk)
    return np.where(pos, h1 / (h1 + 1j * h0), out)


def theodorsen_jones(k):
    """R. T. Jones's two-pole approximation of :func:`theodorsen` (k > 0)."""
    k = np.asarray(k, dtype=float)
    return 1.0 - 0.165 / (1.0 - 0.0455j / k) - 0.335 / (1.0 - 0.3j / k)


def wake_lag(x, chord, forward_speed: float, dt: float):
    """Theodorsen's lag of periodic samples ``x`` (N, ...) over whole periods at the uniform step
    ``dt`` [s]: harmonic n of x (frequency n / (N dt)) times C(k_n), k_n = ω_n c / (2 U), with
    ``chord`` c [m] broadcast against x's trailing axes; x unchanged at U = 0."""
    x = np.asarray(x, dtype=float)
    if forward_speed <= 0.0:
        return x
    n = x.shape[0]
    omega = 2.0 * math.pi * np.fft.rfftfreq(n, dt)
    k = omega.reshape((-1,) + (1,) * (x.ndim - 1)) * np.asarray(chord) / (2.0 * forward_speed)
    return np.fft.irfft(theodorsen(k) * np.fft.rfft(x, axis=0), n, axis=0)


def _dot(a, b):
    return np.einsum("...k,...k->...", a, b)


def strip_forces(W, e_c, n, s, chord, area, omega_p, *, density: float, slope: float,
                 aspect_ratio: float, c_n90: float, c_d0: float = C_D0,
                 stall_angle: float = STALL_ANGLE, stall_width: float = STALL_WIDTH,
                 lift_scale: float = 1.0, c_rot: float = C_ROT, lag=None):
    """The circulatory force of the water on each strip and where it acts.

    Args: arrays broadcast over (..., strips): W (..., 3) the water's velocity relative to the
    mid-chord [m/s]; e_c, n, s (..., 3) unit chord (leading to trailing edge), normal and span
    (n × e_c); chord [m], area [m²]; omega_p the nose-up pitch rate about s [rad/s]. ``lag``:
    None (quasi-steady) or a function lagging (N, strips) periodic samples (the wake's lag of
    the module's text, :func:`wake_lag`), applied to W·n̂ and to the rotational force.

    Returns: F (..., 3) [N], the chordwise point where it acts as a fraction of the chord from
    the leading edge (...), and σ (...).
    """
    W = W - _dot(W, s)[..., None] * s
    if lag is not None:
        w = _dot(W, n)
        W = W + (lag(w) - w)[..., None] * n
    f_c, f_n, x_cp, sig = strip_components(
        _dot(W, n), _dot(W, e_c), np.sqrt(_dot(W, W)), chord, area, omega_p, density=density,
        slope=slope, aspect_ratio=aspect_ratio, c_n90=c_n90, c_d0=c_d0,
        stall_angle=stall_angle, stall_width=stall_width, lift_scale=lift_scale, c_rot=c_rot,
        lag=lag)
    F = f_c[..., None] * e_c + f_n[..., None] * n
    return F, x_cp, sig


def strip_components(w_n, w_c, speed, chord, area, omega_p, *, density: float, slope: float,
                     aspect_ratio: float, c_n90: float, c_d0: float = C_D0,
                     stall_angle: float = STALL_ANGLE, stall_width: float = STALL_WIDTH,
                     lift_scale: float = 1.0, c_rot: float = C_ROT, lag=None):
    """:func:`strip_forces` in the strip's own axes: from the water's velocity in the chord
    plane given by its components w_n = W·n̂, w_c = W·ê_c [m/s] and its speed V = |W|
    (= √(w_n² + w_c²)), the circulatory force's components along ê_c and n̂ [N], the chordwise
    point where it acts (a fraction of the chord from the leading edge) and σ; arrays broadcast
    over (..., strips), the other arguments as in :func:`strip_forces` (``lag`` applied to the
    rotational force; the incidence's lag is the caller's)."""
    moving = speed > 0.0
    if moving.all():  # the same values without the masks' cost
        sin_a, cos_a = w_n / speed, w_c / speed
    else:
        safe = np.where(moving, speed, 1.0)
        sin_a = np.where(moving, w_n / safe, 0.0)
        cos_a = np.where(moving, w_c / safe, 1.0)
    cl, cd, sig = coefficients(sin_a, cos_a, slope=slope, aspect_ratio=aspect_ratio,
                               c_n90=c_n90, c_d0=c_d0, stall_angle=stall_angle,
                               stall_width=stall_width, lift_scale=lift_scale)
    q = (0.5 * density) * area * (speed * speed)
    f_c = q * (cd * cos_a - cl * sin_a)
    forward = cos_a >= 0.0  # the flow meets the leading edge
    rot = (c_rot * density) * w_c * chord * area * omega_p
    if lag is not None:
        rot = lag(rot)
    f_n = q * (cl * cos_a + cd * sin_a) + rot
    x_cp = (1.0 - sig) * (0.75 - 0.5 * forward) + sig * 0.5  # ¼ forward, ¾ from the back
    return f_c, f_n, x_cp, sig


def added_mass_forces(W, e_c, n, accel_n, omega_p, mass):
    """The non-circulatory forces [N] of the water on each strip and where they act (chord
    fractions from the leading edge): ``[(−m_a a_n n̂, ½), (m_a ω_p (W·ê_c) n̂, ¾ or ¼)]``, with
    ``accel_n`` the mid-chord's normal acceleration [m/s²] and ``mass`` m_a [kg] (the module's
    text); W, e_c, n as in :func:`strip_forces`."""
    wc = _dot(W, e_c)
    inertial = (-mass * accel_n)[..., None] * n
    convective = (mass * omega_p * wc)[..., None] * n
    return [(inertial, np.full(np.shape(wc), 0.5)),
            (convective, np.where(wc >= 0.0, 0.75, 0.25))]

