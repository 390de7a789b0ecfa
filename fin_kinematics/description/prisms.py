"""Volume integrals of right prisms from the area moments of their sections (no triangles).

A prism here is a plane polygon (u, v) swept along the third axis w from w0 to w1; the fin's
tubes, lateral foil and tip plate are such prisms (their meshes' vertices are rounded to the
grid coordinate by coordinate, so they stay exact prisms). Each integral over the prism
separates, ``∫ f(u, v) g(w) dV = ∫_S f dA · ∫ g dw``, and the section's moments of order <= 2
are sums over its edges (Green's theorem; C. Steger, "On the calculation of arbitrary moments of
polygons", 1996):

    A = 1/2 Σ c_i,  S_u = 1/6 Σ (u_i + u_j) c_i,  S_uu = 1/12 Σ (u_i² + u_i u_j + u_j²) c_i,
    S_uv = 1/24 Σ (u_i v_j + 2 u_i v_i + 2 u_j v_j + u_j v_i) c_i,  c_i = u_i v_j - u_j v_i,

j = i + 1 around the polygon. They equal the divergence-theorem integrals of the prism's closed
mesh (:func:`.inertials.volume_integrals`) to round-off. Units: m (and m^k for the moments).
"""

from __future__ import annotations

import numpy as np

#: The integrals' order (as :func:`.inertials.volume_integrals`): 1, x, y, z, x², y², z², xy,
#: yz, zx, as index pairs of the coordinates (-1: none).
_TERMS = ((-1, -1), (0, -1), (1, -1), (2, -1), (0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (2, 0))


def section_moments(u: np.ndarray, v: np.ndarray) -> tuple[float, ...]:
    """(A, S_u, S_v, S_uu, S_vv, S_uv) of the polygon through the points (u_i, v_i) [m], in
    order around it, either way round (the moments of the region it bounds: A > 0)."""
    u, v = np.asarray(u, dtype=float), np.asarray(v, dtype=float)
    uj, vj = np.concatenate((u[1:], u[:1])), np.concatenate((v[1:], v[:1]))
    c = u * vj - uj * v
    area = c.sum() / 2.0
    moments = (area, ((u + uj) * c).sum() / 6.0, ((v + vj) * c).sum() / 6.0,
               ((u * u + u * uj + uj * uj) * c).sum() / 12.0,
               ((v * v + v * vj + vj * vj) * c).sum() / 12.0,
               ((u * vj + 2.0 * u * v + 2.0 * uj * vj + uj * v) * c).sum() / 24.0)
    sign = 1.0 if area >= 0.0 else -1.0
    return tuple(float(sign * m) for m in moments)


def prism_integrals(moments: tuple[float, ...], w0: float, w1: float,
                    axes: tuple[int, int, int]) -> np.ndarray:
    """The integrals (10,) of 1, x, y, z, x², y², z², xy, yz, zx over the prism of a section
    with :func:`section_moments` ``moments`` swept from ``w0`` to ``w1`` [m]; ``axes``: the
    coordinate (0 x, 1 y, 2 z) that u, v and w are."""
    area, su, sv, suu, svv, suv = moments
    lo, hi = min(w0, w1), max(w0, w1)
    length, first, second = hi - lo, (hi * hi - lo * lo) / 2.0, (hi ** 3 - lo ** 3) / 3.0
    a, b, w = axes
    value = {(-1, -1): area * length, (a, -1): su * length, (b, -1): sv * length,
             (w, -1): area * first, (a, a): suu * length, (b, b): svv * length,
             (w, w): area * second}
    for (i, j), x in (((a, b), suv * length), ((b, w), sv * first), ((a, w), su * first)):
        value[i, j] = value[j, i] = x
    return np.array([value[t] for t in _TERMS])

