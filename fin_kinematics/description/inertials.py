"""Mass properties of the fin's links, from the meshes of :mod:`.meshes` and their densities.

Each link's volume integrals (1, x, y, z, x², y², z², xy, yz, zx over its parts, each weighted by
its density) are sums over the triangles of its closed meshes, by the divergence theorem
(D. Eberly, "Polyhedral Mass Properties (Revisited)", 2002): the polyhedra's exact mass
properties, computed on the mesh arrays without building mesh objects. Parts that are prisms
(tubes, the foil, the tip plate) carry the same integrals from their sections
(:mod:`.prisms`, equal to round-off), and their meshes are made only when read.

Units: kg, m, kg m^2.  Each inertial is the LEFT fin's, in its link's frame: the centre of mass
and the inertia tensor about it (axes parallel to the link frame); the ``fin`` macro mirrors them
for the right fin.  :func:`render_inertials_xacro` writes them as the ``fin_inertials`` property
that ``urdf/fin.xacro`` reads.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from ..errors import FinValueError
from .meshes import Part, Solid, build_parts
from .parameters import default_parameters

#: Relative size below which a centre-of-mass coordinate or product of inertia is round-off of an
#: exactly symmetric mesh, and written as 0.
SNAP = 1e-9


@dataclass(frozen=True)
class Inertial:
    """Mass [kg], centre of mass (3,) [m], inertia (3, 3) about it [kg m^2], in the link frame."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


def combine(masses: list[float], coms: list[np.ndarray], inertias: list[np.ndarray]) -> Inertial:
    """The inertial of rigidly joined bodies, each given about its own centre of mass
    (parallel-axis theorem)."""
    mass = float(sum(masses))
    com = sum(m * c for m, c in zip(masses, coms)) / mass
    inertia = np.zeros((3, 3))
    for m, c, i in zip(masses, coms, inertias):
        r = c - com
        inertia += i + m * (r @ r * np.eye(3) - np.outer(r, r))
    return _snapped(mass, com, inertia)


def _snapped(mass: float, com: np.ndarray, inertia: np.ndarray) -> Inertial:
    """The inertial with round-off of exact symmetry (below :data:`SNAP`) written as 0."""
    com, inertia = _snap(np.array([mass]), com[None], inertia[None])
    return Inertial(mass, com[0], inertia[0])


_OFF_DIAGONAL = ~np.eye(3, dtype=bool)


def _snap(mass: np.ndarray, com: np.ndarray, inertia: np.ndarray
          ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_snapped` for (n,) masses, (n, 3) centres and (n, 3, 3) inertias."""
    trace = np.trace(inertia, axis1=1, axis2=2)[:, None]
    gyration = np.sqrt(trace / mass[:, None])
    com = np.where(np.abs(com) < SNAP * gyration, 0.0, com) + 0.0
    inertia = 0.5 * (inertia + np.swapaxes(inertia, 1, 2))
    noise = (np.abs(inertia) < SNAP * trace[:, :, None]) & _OFF_DIAGONAL
    return com, np.where(noise, 0.0, inertia) + 0.0


def volume_integrals(triangles: np.ndarray, weights: np.ndarray | float = 1.0,
                     starts: np.ndarray | None = None) -> np.ndarray:
    """The integrals of 1, x, y, z, x², y², z², xy, yz, zx over the volume that closed triangles
    (n, 3, 3) [m] bound (outward winding), each triangle's terms times its ``weights`` (a
    density [kg/m^3]: then the integrals of the mass): shape (10,); or, with ``starts`` (the
    first triangle of each body, increasing from 0), one row per body: (bodies, 10)."""
    # one contiguous row per vertex coordinate (strided columns cost more than the arithmetic)
    (x0, y0, z0), (x1, y1, z1), (x2, y2, z2) = np.ascontiguousarray(
        np.asarray(triangles, float).transpose(1, 2, 0))
    ax, ay, az = x1 - x0, y1 - y0, z1 - z0
    bx, by, bz = x2 - x0, y2 - y0, z2 - z0
    nx, ny, nz = (ay * bz - az * by), (az * bx - ax * bz), (ax * by - ay * bx)
    if not (np.ndim(weights) == 0 and float(weights) == 1.0):  # x 1.0 is exact: skipped
        w = np.broadcast_to(np.asarray(weights, dtype=float), x0.shape)
        nx, ny, nz = nx * w, ny * w, nz * w
    terms = np.empty((10, x0.size))
    f2 = []
    for k, (n, u0, u1, u2) in enumerate(((nx, x0, x1, x2), (ny, y0, y1, y2), (nz, z0, z1, z2))):
        t0 = u0 + u1
        f1 = t0 + u2
        t1 = u0 * u0
        t2 = t1 + u1 * t0
        f2k = t2 + u2 * f1
        f3 = u0 * t1 + u1 * t2 + u2 * f2k
        if k == 0:
            terms[0] = n * f1 / 6.0
        terms[1 + k] = n * f2k / 24.0
        terms[4 + k] = n * f3 / 60.0
        f2.append((n, f1, f2k, u0, u1, u2))
    # xy from the x terms, yz from the y terms, zx from the z terms: n_u (v0 g0 + v1 g1 + v2 g2)
    # with g_i = f2 + u_i (f1 + u_i)
    for k, (v0, v1, v2) in enumerate(((y0, y1, y2), (z0, z1, z2), (x0, x1, x2))):
        n, f1, f2k, u0, u1, u2 = f2[k]
        terms[7 + k] = n * (v0 * (f2k + u0 * (f1 + u0)) + v1 * (f2k + u1 * (f1 + u1))
                            + v2 * (f2k + u2 * (f1 + u2))) / 120.0
    if starts is None:
        return terms.sum(axis=1)
    return np.add.reduceat(terms, starts, axis=1).T


def inertials_of_integrals(rows: np.ndarray) -> list[Inertial]:
    """The inertials (about their centres of mass) of bodies' mass integrals (n, 10)."""
    m = rows[:, 0]
    com = rows[:, 1:4] / m[:, None]
    sxx, syy, szz, sxy, syz, szx = rows[:, 4:].T
    about_origin = np.stack([np.stack([syy + szz, -sxy, -szx], 1),
                             np.stack([-sxy, sxx + szz, -syz], 1),
                             np.stack([-szx, -syz, sxx + syy], 1)], 1)
    shift = np.einsum("ni,ni->n", com, com)[:, None, None] * np.eye(3) \
        - com[:, :, None] * com[:, None, :]
    com, inertia = _snap(m, com, about_origin - m[:, None, None] * shift)
    return [Inertial(float(mi), c, i) for mi, c, i in zip(m, com, inertia)]


def solid_integrals(solids: list[Solid]) -> list[np.ndarray]:
    """The volume integrals (10,) of each solid (density 1), computed once per solid (kept on
    it; a joined solid sums its pieces'); those not yet known in one pass over their
    triangles."""
    todo: dict[int, Solid] = {}
    tris, counts = [], []
    for solid in solids:
        pieces = solid.pieces or (solid,)
        if solid.pieces is not None and all(p.integrals is None and id(p) not in todo
                                            for p in pieces):
            # every piece new: the joined solid's triangles are theirs, in order
            todo.update((id(p), p) for p in pieces)
            tris.append(solid.vertices[solid.faces])
            counts += [len(p.faces) for p in pieces]
            continue
        for piece in pieces:
            if piece.integrals is None and id(piece) not in todo:
                todo[id(piece)] = piece
                tris.append(piece.vertices[piece.faces])
                counts.append(len(piece.faces))
    if todo:
        starts = np.cumsum([0] + counts[:-1])
        rows = volume_integrals(np.concatenate(tris), 1.0, starts)
        for s, row in zip(todo.values(), rows):
            s.integrals = row
    return [solid.integrals if solid.pieces is None
            else np.sum([p.integrals for p in solid.pieces], axis=0) for solid in solids]


def inertials_of_links(links: dict[str, list[Part]]) -> dict[str, Inertial]:
    """The inertial of each link's parts (each a closed mesh of one density), in its frame."""
    integrals = iter(solid_integrals([part.solid for parts in links.values() for part in parts]))
    rows = np.array([sum(part.density * next(integrals) for part in parts)
                     for parts in links.values()])
    return dict(zip(links, inertials_of_integrals(rows)))


def link_inertials(params: dict[str, float]) -> dict[str, Inertial]:
    """Every link's inertial (left fin, link frame), combining its parts' materials."""
    return inertials_of_links(build_parts(params))


def _f(value: float) -> str:
    return f"{value:.9g}"


def render_inertials_xacro(inertials: dict[str, Inertial], asa_fill: float | None = None) -> str:
    """The text of ``urdf/fin_inertials.xacro`` for these inertials.

    ``asa_fill`` is the FDM fill they assume, stated in the header (default: the one of
    ``fin_parameters.xacro``).
    """
    if asa_fill is None:
        asa_fill = default_parameters()["asa_fill"]
    entries = []
    for link, i in inertials.items():
        t = i.inertia
        entries.append(
            f"    {link}=dict(mass={_f(i.mass)}, com=[{', '.join(_f(c) for c in i.com)}], "
            f"ixx={_f(t[0, 0])}, ixy={_f(t[0, 1])}, ixz={_f(t[0, 2])}, "
            f"iyy={_f(t[1, 1])}, iyz={_f(t[1, 2])}, izz={_f(t[2, 2])})")
    body = ",\n".join(entries)
    return f"""<?xml version="1.0"?>
<!--
  GENERATED by `python -m fin_kinematics.description.generate` from the meshes of
  fin_kinematics.description.meshes: do not edit, regenerate.
  Mass properties of the LEFT fin's links (the fin macro mirrors them for side:=right), each in
  its link's frame: mass [kg], centre of mass com [m], inertia about the com [kg m^2].
  FDM-printed ASA parts assume a fill (solid fraction) of {_f(asa_fill)} (fin_asa_fill).
-->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="fin_inertials" value="${{dict(
{body})}}"/>
</robot>
"""


def write_inertials_xacro(params: dict[str, float], path: Path) -> None:
    """Compute the inertials for ``params``; write them as ``fin_inertials.xacro`` at ``path``."""
    inertials = link_inertials(params)
    for link, i in inertials.items():
        values = np.concatenate([[i.mass], i.com, i.inertia.ravel()])
        if not (np.all(np.isfinite(values)) and i.mass > 0):
            raise FinValueError(f"the design parameters give link {link} no valid mass "
                                f"properties (mass {i.mass:g} kg): its parts are degenerate; "
                                f"check the part sizes")
    text = render_inertials_xacro(inertials, asa_fill=params["asa_fill"])
    Path(path).write_text(text, encoding="utf-8")
