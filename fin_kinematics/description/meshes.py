"""Visual/collision meshes of the fin's links, built with trimesh from the xacro parameters.

Units: metres and kg/m^3.  Every mesh is expressed in its own link's frame (as in ``fin.xacro``),
for the LEFT fin at rest (REP 103: x forward along the motor axis, y toward the left fin's tip,
z up); :func:`mirror` makes the right fin's meshes.  A link is a list of :class:`Part`s, each a
closed (watertight) body or set of bodies of one material; parts of one link do not overlap, so
their mass properties add up.  Every dimension comes from ``urdf/fin_parameters.xacro``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache
from pathlib import Path

import math

import numpy as np
import trimesh
from trimesh.exchange.stl import export_stl

from ..errors import FinValueError
from .prisms import prism_integrals, section_moments

#: Facets around a cylinder, stations along each side of the NACA section and along the tip plate,
#: subdivisions of the icospheres: the mesh resolution (not dimensions).
CYLINDER_SECTIONS = 32
FOIL_STATIONS = 32
TIP_STATIONS = 40
SPHERE_SUBDIVISIONS = 2
#: Vertices are rounded to this grid [m], so meshes and STL bytes do not carry round-off noise.
GRID = 1e-7

#: The links, in the order of ``fin.xacro``.
LINKS = ("fin_base", "lateral_link", "connector_sleeve", "connector", "rear_crank", "rear_slide",
         "rear_link", "compliant_1", "compliant_2", "compliant_3")

#: Shape parameters that must be strictly positive (the kinematic ones are checked on resolve).
_SHAPE = ("leading_edge", "H3_petg", "sheet_width", "rib_size", "rib_pitch", "servo_length",
          "servo_width", "servo_height", "shaft_diameter", "hub_diameter", "hub_length",
          "rod_diameter", "sleeve_diameter", "ball_diameter", "ball_housing_diameter",
          "connector_sleeve_end", "connector_rod_start", "rear_sleeve_end", "rear_rod_start")

# Rotations taking the z axis of trimesh's primitives onto x or y (cyclic permutations, det = +1).
_ONTO = {"x": np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]),
         "y": np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]),
         "z": np.eye(3)}
_AXIS = {"x": 0, "y": 1, "z": 2}


class Solid:
    """A closed triangle mesh as arrays: vertices (n, 3) [m] on the :data:`GRID`, faces (m, 3)
    wound outward (read-only: a solid may be shared by several parts). ``pieces``: the solids
    it joins (:func:`_join`), else None; ``integrals``: its volume integrals once computed
    (:func:`~.inertials.solid_integrals`). A solid made by :meth:`lazy` knows its integrals
    and builds its mesh when first read."""

    __slots__ = ("_vertices", "_faces", "_make", "pieces", "integrals")

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, pieces: tuple | None = None):
        vertices.flags.writeable = False
        faces.flags.writeable = False
        self._vertices, self._faces, self._make = vertices, faces, None
        self.pieces, self.integrals = pieces, None

    @classmethod
    def lazy(cls, make, integrals: np.ndarray) -> "Solid":
        """The solid ``make()`` returns, its volume ``integrals`` (10,) known without it: the
        mesh is made when its vertices or faces are first read."""
        self = cls.__new__(cls)
        self._vertices = self._faces = None
        self._make, self.pieces, self.integrals = make, None, integrals
        return self

    def _built(self) -> None:
        if self._vertices is None:
            solid = self._make()
            self._vertices, self._faces, self._make = solid.vertices, solid.faces, None

    @property
    def vertices(self) -> np.ndarray:
        self._built()
        return self._vertices

    @property
    def faces(self) -> np.ndarray:
        self._built()
        return self._faces

    def __iter__(self):
        return iter((self.vertices, self.faces))


@dataclass(frozen=True)
class Part:
    """One material body of a link: a closed mesh [m] in the link frame and its density [kg/m^3]."""

    name: str
    solid: Solid
    density: float

    @cached_property
    def mesh(self) -> trimesh.Trimesh:
        """The part as a trimesh mesh of its own (made when first read)."""
        return trimesh.Trimesh(self.solid.vertices.copy(), self.solid.faces.copy(),
                               process=False)


def signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    """The volume [m^3] a closed mesh encloses, negative when its faces are wound inward."""
    (ax, ay, az), (bx, by, bz), (cx, cy, cz) = (vertices[faces[:, k]].T for k in range(3))
    return float(ax @ (by * cz - bz * cy) + ay @ (bz * cx - bx * cz)
                 + az @ (bx * cy - by * cx)) / 6.0


def _closed(vertices: np.ndarray, faces: np.ndarray, outward: bool = False) -> Solid:
    """A mesh with its vertices on the :data:`GRID` and its faces wound outward (``outward``:
    they are, as trimesh's primitives of positive size)."""
    vertices = np.round(np.asarray(vertices, dtype=float) / GRID) * GRID + 0.0
    faces = np.asarray(faces, dtype=np.int64)
    if not outward and signed_volume(vertices, faces) < 0.0:
        faces = faces[:, ::-1]
    return Solid(vertices, faces)


def _concatenate(meshes: list) -> trimesh.Trimesh:
    """The meshes (or solids) as one mesh of separate bodies (no vertex merging, no boolean
    union)."""
    offsets = np.cumsum([0] + [len(m.vertices) for m in meshes[:-1]])
    return trimesh.Trimesh(np.vstack([m.vertices for m in meshes]),
                           np.vstack([m.faces + o for m, o in zip(meshes, offsets)]),
                           process=False)


# trimesh's primitives at unit size, scaled exactly: a cylinder's vertices are (cos, sin) r and
# +-height/2, an annulus's (cos, sin) r_min or r_max, a box's +-extents/2, so scaling the unit
# primitive (radii 1 and 2, height 2: powers of two) gives trimesh's own vertices bit for bit.
# Below FEATURE [m], where trimesh would merge vertices or drop slivers, trimesh itself is called.
FEATURE = 1e-5


@lru_cache(maxsize=None)
def _unit(kind: str, sections: int) -> tuple[np.ndarray, np.ndarray]:
    if kind == "cylinder":
        m = trimesh.creation.cylinder(1.0, 2.0, sections=sections)
    elif kind == "annulus":
        m = trimesh.creation.annulus(1.0, 2.0, 2.0, sections=sections)
    else:
        m = trimesh.creation.box(extents=[1.0, 1.0, 1.0])
    v, f = np.array(m.vertices), np.array(m.faces, dtype=np.int64)
    v.flags.writeable = f.flags.writeable = False
    return v, f


def _revolved(radius: float, height: float, bore: float) -> tuple[np.ndarray, np.ndarray]:
    """trimesh's cylinder (``bore`` = 0) or annulus on the z axis, centred on the origin."""
    half = abs(float(height)) / 2.0
    small = min(radius - bore, half, radius * math.sin(math.pi / CYLINDER_SECTIONS))
    if bore > 0.0:
        if small < FEATURE or bore < FEATURE:
            m = trimesh.creation.annulus(bore, radius, height, sections=CYLINDER_SECTIONS)
            return m.vertices, m.faces
        v, f = _unit("annulus", CYLINDER_SECTIONS)
        outer = v[:, 0] ** 2 + v[:, 1] ** 2 > 2.25
        s = np.where(outer, float(radius) / 2.0, float(bore))
        return v * np.column_stack([s, s, np.full(len(v), half)]), f
    if small < FEATURE:
        m = trimesh.creation.cylinder(radius, height, sections=CYLINDER_SECTIONS)
        return m.vertices, m.faces
    v, f = _unit("cylinder", CYLINDER_SECTIONS)
    return v * [float(radius), float(radius), half], f


@lru_cache(maxsize=256)
def _icosphere(radius: float) -> tuple[np.ndarray, np.ndarray]:
    m = trimesh.creation.icosphere(SPHERE_SUBDIVISIONS, radius)
    v, f = np.array(m.vertices), np.array(m.faces, dtype=np.int64)
    v.flags.writeable = f.flags.writeable = False
    return v, f


#: Solids kept for reuse: a variant that changes some dimensions rebuilds only the parts they
#: shape (the primitives are pure functions of their sizes).
CACHED_SOLIDS = 2048


def _on_grid(x):
    """Coordinates rounded to the :data:`GRID`, as :func:`_closed` rounds a mesh's."""
    return np.round(np.asarray(x, dtype=float) / GRID) * GRID + 0.0


def _on_grid_1(x: float) -> float:
    """:func:`_on_grid` of one coordinate (the same halves-to-even rounding)."""
    return round(x / GRID) * GRID + 0.0


#: The coordinates (0 x, 1 y, 2 z) that _ONTO takes a primitive's x, y and z onto.
_ONTO_AXES = {a: tuple(int(np.flatnonzero(m[:, k])[0]) for k in range(3))
              for a, m in _ONTO.items()}


@lru_cache(maxsize=64)
def _rim(sections: int) -> tuple[np.ndarray, np.ndarray]:
    """The top-cap rim vertices of the unit cylinder and annulus (:func:`_unit`), in order
    around the axis: (cylinder rim (n,), annulus outer rim, annulus inner rim) indices."""
    rims = []
    for kind, radii in (("cylinder", (1.0,)), ("annulus", (2.0, 1.0))):
        v, _ = _unit(kind, sections)
        r = np.hypot(v[:, 0], v[:, 1])
        for radius in radii:
            idx = np.flatnonzero((v[:, 2] > 0.0) & (np.abs(r - radius) < 1e-9))
            rims.append(idx[np.argsort(np.arctan2(v[idx, 1], v[idx, 0]))])
    return tuple(rims)


@lru_cache(maxsize=CACHED_SOLIDS)
def _tube_section(radius: float, bore: float) -> tuple[float, ...]:
    """The :func:`~.prisms.section_moments` of a tube's (or cylinder's) cross-section, its
    vertices as :func:`_revolved` scales them and :func:`_closed` rounds them."""
    cylinder, outer, inner = _rim(CYLINDER_SECTIONS)
    if bore <= 0.0:
        v, _ = _unit("cylinder", CYLINDER_SECTIONS)
        return section_moments(*(_on_grid(v[cylinder, k] * float(radius)) for k in (0, 1)))
    v, _ = _unit("annulus", CYLINDER_SECTIONS)
    out = section_moments(*(_on_grid(v[outer, k] * (float(radius) / 2.0)) for k in (0, 1)))
    hole = section_moments(*(_on_grid(v[inner, k] * float(bore)) for k in (0, 1)))
    return tuple(a - b for a, b in zip(out, hole))


@lru_cache(maxsize=CACHED_SOLIDS)
def _tube(axis: str, start: float, end: float, radius: float, bore: float = 0.0) -> Solid:
    """A cylinder (``bore`` = 0) or a tube on a coordinate axis, from ``start`` to ``end``;
    its integrals from its section (a prism), its mesh made when read."""
    bore = bore if bore > 0.0 else 0.0

    def make() -> Solid:
        v, f = _revolved(radius, end - start, bore)
        vertices = (v + [0.0, 0.0, 0.5 * (start + end)]) @ _ONTO[axis].T
        return _closed(vertices, f, outward=True)  # a proper rotation of an outward primitive

    half = abs(float(end - start)) / 2.0
    small = min(radius - bore, half, radius * math.sin(math.pi / CYLINDER_SECTIONS))
    if small < FEATURE or 0.0 < bore < FEATURE:
        return make()  # trimesh's own primitive (merged vertices): integrated as a mesh
    mid = 0.5 * (start + end)
    w0, w1 = _on_grid_1(-half + mid), _on_grid_1(half + mid)
    # the primitive's (x, y, z) onto the axis: z along it, (x, y) as _ONTO permutes them
    return Solid.lazy(make, prism_integrals(_tube_section(radius, bore), w0, w1,
                                            _ONTO_AXES[axis]))


def _box(lower: tuple[float, float, float], upper: tuple[float, float, float]) -> Solid:
    """An axis-aligned box between two corners."""
    return _box_of(*(float(x) for x in lower), *(float(x) for x in upper))


@lru_cache(maxsize=CACHED_SOLIDS)
def _box_of(x0: float, y0: float, z0: float, x1: float, y1: float, z1: float) -> Solid:
    lower, upper = (x0, y0, z0), (x1, y1, z1)
    lo, hi = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    v, f = _unit("box", 0)
    return _closed(v * (hi - lo) + 0.5 * (lo + hi), f, outward=bool(np.all(hi > lo)))


def _boxes(lower: np.ndarray, upper: np.ndarray) -> tuple[list[Solid], Solid]:
    """:func:`_box` of each row of corners (k, 3) [m], bit for bit, in one pass of array
    operations; and the boxes but the first :func:`_join`-ed (each box's vertices a view of
    the joined solid's)."""
    lo, hi = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    if not np.all(hi > lo):
        boxes = [_box(tuple(a), tuple(b)) for a, b in zip(lo.tolist(), hi.tolist())]
        return boxes, _join(boxes[1:])
    v, f = _unit("box", 0)
    vertices = v[None] * (hi - lo)[:, None] + (0.5 * (lo + hi))[:, None]
    vertices = np.round(vertices / GRID) * GRID + 0.0
    boxes = [Solid(b, f) for b in vertices]
    rest = len(boxes) - 1
    faces = (f[None] + len(v) * np.arange(rest)[:, None, None]).reshape(-1, 3)
    return boxes, Solid(vertices[1:].reshape(-1, 3), faces, tuple(boxes[1:]))


@lru_cache(maxsize=CACHED_SOLIDS)
def _sphere(center: tuple[float, float, float], radius: float, hollow: float = 0.0) -> Solid:
    """A ball, or a spherical shell of inner radius ``hollow`` (an inward-facing inner sphere)."""
    vertices, faces = _icosphere(float(radius))
    if hollow > 0.0:
        iv, if_ = _icosphere(float(hollow))
        faces = np.vstack([faces, if_[:, ::-1] + len(vertices)])
        vertices = np.vstack([vertices, iv])
    return _closed(vertices + np.asarray(center, dtype=float), faces, outward=hollow < radius)


def _prism(lower: np.ndarray, upper: np.ndarray, plane: str, start: float,
           end: float) -> Solid:
    """A flat section extruded along the third axis from ``start`` to ``end``.

    The section lies in ``plane`` (two axis names, "uv") between the chains ``lower`` and
    ``upper`` ((n, 2) points (u, v) at the same increasing u, lower v < upper v); where both chains
    meet (equal points, e.g. a pointed leading edge) they share a vertex. Its integrals come
    from its section (the mesh is this prism exactly: rounded coordinate by coordinate); its
    mesh is made when read.
    """
    shared = np.all(lower == upper, axis=1)
    own, faces = _prism_faces(tuple(shared.tolist()))
    uv = np.vstack([lower, upper[own]])  # counter-clockwise: along lower, back along upper
    m = len(uv)
    depth = 3 - _AXIS[plane[0]] - _AXIS[plane[1]]

    def make() -> Solid:
        vertices = np.zeros((2 * m, 3))
        for k, axis in enumerate(plane):
            vertices[:, _AXIS[axis]] = np.tile(uv[:, k], 2)
        vertices[:, depth] = np.repeat([start, end], m)
        return _closed(vertices, faces)

    uv = np.ascontiguousarray(uv, dtype=float)
    moments = _loop_moments(uv.tobytes())
    return Solid.lazy(make, prism_integrals(moments, _on_grid_1(start), _on_grid_1(end),
                                            (_AXIS[plane[0]], _AXIS[plane[1]], depth)))


@lru_cache(maxsize=CACHED_SOLIDS)
def _loop_moments(uv: bytes) -> tuple[float, ...]:
    """The :func:`~.prisms.section_moments` of a section loop (its (m, 2) points' bytes), on
    the :data:`GRID` (a section swept to other lengths is integrated once)."""
    section = _on_grid(np.frombuffer(uv).reshape(-1, 2))
    return section_moments(section[:, 0], section[:, 1])


@lru_cache(maxsize=64)
def _prism_faces(shared: tuple[bool, ...]) -> tuple[np.ndarray, np.ndarray]:
    """The faces of :func:`_prism` for chains of ``len(shared)`` points that meet where
    ``shared``; and the upper chain's own points, in the loop's order (last to first)."""
    n = len(shared)
    upper_index = list(range(n))
    own = []
    m = n
    for i in range(n - 1, -1, -1):
        if not shared[i]:
            upper_index[i] = m
            own.append(i)
            m += 1
    caps = []
    for i in range(n - 1):
        a0, a1, b0, b1 = i, i + 1, upper_index[i], upper_index[i + 1]
        caps += [t for t in ((a0, a1, b1), (a0, b1, b0)) if len(set(t)) == 3]
    caps = np.array(caps)
    sides = [(j, (j + 1) % m, (j + 1) % m + m) for j in range(m)]
    sides += [(j, (j + 1) % m + m, j + m) for j in range(m)]
    faces = np.vstack([caps + m, caps[:, ::-1], sides]).astype(np.int64)
    own = np.array(own, dtype=np.int64)
    faces.flags.writeable = own.flags.writeable = False
    return own, faces


def naca_half_thickness(x_over_c: np.ndarray, thickness_ratio: float) -> np.ndarray:
    """Half thickness / chord of a symmetric NACA 4-digit section with a closed trailing edge."""
    x = np.asarray(x_over_c, dtype=float)
    return 5.0 * thickness_ratio * (0.2969 * np.sqrt(x) - 0.1260 * x - 0.3516 * x**2
                                    + 0.2843 * x**3 - 0.1036 * x**4)


def _foil(p: dict[str, float], start: float, end: float) -> Solid:
    """The lateral link's NACA0022 section (chord x, leading edge at +x), y in [start, end]."""
    return _foil_of(p["lateral_chord"], p["leading_edge"], start, end)


@lru_cache(maxsize=CACHED_SOLIDS)
def _foil_of(chord: float, leading_edge: float, start: float, end: float) -> Solid:
    """:func:`_foil` of these sizes [m]."""
    return _prism(*_foil_section(chord, leading_edge), "xz", start, end)


@lru_cache(maxsize=64)
def _foil_section(chord: float, leading_edge: float) -> tuple[np.ndarray, np.ndarray]:
    """The foil's lower and upper chains (x, z) [m] (read-only: shared by its lengths)."""
    s = 0.5 * (1.0 - np.cos(np.linspace(np.pi, 0.0, FOIL_STATIONS + 1)))  # x/c, TE to LE
    half = chord * naca_half_thickness(s, 0.22)
    half[[0, -1]] = 0.0  # pointed trailing and leading edges
    x = leading_edge - chord * s
    lower, upper = np.column_stack([x, -half]), np.column_stack([x, half])
    lower.flags.writeable = upper.flags.writeable = False
    return lower, upper


def _tip_plate(p: dict[str, float]) -> Solid:
    """The carbon tip plate of :func:`_tip_plate_of` with the parameters ``p``."""
    return _tip_plate_of(p["H3_petg"], p["H3"], p["leading_edge"], p["tip_chord"],
                         p["tip_thickness"])


@lru_cache(maxsize=CACHED_SOLIDS)
def _tip_plate_of(H3_petg: float, H3: float, leading_edge: float, tip_chord: float,
                  tip_thickness: float) -> Solid:
    """The carbon tip plate, from y = H3_petg to H3 (its tip), thickness along z.

    Planform, with eta = 0 at the root and 1 at the tip: leading edge x = leading_edge (1 - eta^2)
    (swept back onto the spine x = 0 at the tip, where the fin_tip frame is); chord
    tip_chord sqrt(1 - eta) (a rounded, parabolic tip).
    """
    y0, y1 = H3_petg, H3
    s = np.linspace(0.0, 1.0, TIP_STATIONS + 1)
    eta = 1.0 - (1.0 - s) ** 2  # stations crowd toward the rounded tip
    y = y0 + (y1 - y0) * eta
    x_le = leading_edge * (1.0 - eta**2)
    x_te = x_le - tip_chord * (1.0 - s)  # = tip_chord sqrt(1 - eta) behind the leading edge
    half = 0.5 * tip_thickness
    return _prism(np.column_stack([y, x_te]), np.column_stack([y, x_le]), "yx", -half, half)


def _sheet(p: dict[str, float], length: float) -> list[Part]:
    """A PETG sheet in the x-y plane from y=0 to ``length``, with transverse ribs on both faces."""
    sheet, ribs = _sheet_solids(p["leading_edge"], p["sheet_width"], p["petg_thickness"],
                                p["rib_size"], p["rib_pitch"], length)
    return [Part("sheet", sheet, p["petg_density"]), Part("ribs", ribs, p["petg_density"])]


@lru_cache(maxsize=CACHED_SOLIDS)
def _sheet_solids(leading_edge: float, sheet_width: float, petg_thickness: float,
                  rib_size: float, rib_pitch: float, length: float) -> tuple[Solid, Solid]:
    """The sheet of :func:`_sheet` and its ribs (one solid)."""
    x0, x1 = leading_edge - sheet_width, leading_edge
    t, rib = 0.5 * petg_thickness, rib_size
    count = max(1, int(length / rib_pitch))
    lower, upper = [(x0, 0.0, -t)], [(x1, length, t)]  # the sheet, then the ribs
    for k in range(count):
        yc = (k + 0.5) * length / count
        lower += [(x0, yc - 0.5 * rib, t), (x0, yc - 0.5 * rib, -t - rib)]
        upper += [(x1, yc + 0.5 * rib, t + rib), (x1, yc + 0.5 * rib, -t)]
    boxes, ribs = _boxes(np.array(lower), np.array(upper))
    return boxes[0], ribs


def _join(solids: list[Solid]) -> Solid:
    """Solids as one solid of separate bodies."""
    offsets = np.cumsum([0] + [len(s.vertices) for s in solids[:-1]])
    return Solid(np.vstack([s.vertices for s in solids]),
                 np.vstack([s.faces + o for s, o in zip(solids, offsets)]), tuple(solids))


def _check(p: dict[str, float]) -> None:
    """Raise :class:`FinValueError` when the shape parameters cannot make closed, disjoint parts."""
    for name in _SHAPE:
        if not p[name] > 0.0:
            raise FinValueError(f"fin parameter {name} = {p[name]} must be > 0")
    rules = (
        (p["shaft_diameter"] < p["hub_diameter"], "shaft_diameter < hub_diameter"),
        (p["rod_diameter"] < p["sleeve_diameter"], "rod_diameter < sleeve_diameter"),
        (p["ball_diameter"] < p["ball_housing_diameter"], "ball_diameter < ball_housing_diameter"),
        (p["hub_diameter"] / 2 < p["L1"], "hub_diameter / 2 < L1"),
        (p["sleeve_diameter"] / 2 < p["connector_rod_start"] * p["L2"],
         "sleeve_diameter / 2 < connector_rod_start * L2"),
        ((p["connector_sleeve_end"] - p["connector_rod_start"]) * p["L2"] > p["dz3_max"],
         "(connector_sleeve_end - connector_rod_start) * L2 > dz3_max"),
        (p["connector_sleeve_end"] * p["L2"] < p["L2"] - p["ball_diameter"] / 2,
         "connector_sleeve_end * L2 < L2 - ball_diameter / 2"),
        (p["hub_diameter"] / 2 < p["rear_rod_start"] * p["L5"],
         "hub_diameter / 2 < rear_rod_start * L5"),
        ((p["rear_sleeve_end"] - p["rear_rod_start"]) * p["L5"] > p["dz4_max"],
         "(rear_sleeve_end - rear_rod_start) * L5 > dz4_max"),
        (p["rear_sleeve_end"] * p["L5"] + p["sleeve_diameter"]
         < p["L5"] - p["ball_housing_diameter"] / 2,
         "rear_sleeve_end * L5 + sleeve_diameter < L5 - ball_housing_diameter / 2"),
        (p["H3_petg"] < p["H3"], "H3_petg < H3"),
        (all(p["rib_size"] < h / max(1, int(h / p["rib_pitch"]))
             for h in (p["H1"], p["H2"], p["H3_petg"])), "ribs narrower than their spacing"),
    )
    for ok, rule in rules:
        if not ok:
            raise FinValueError(f"fin mesh parameters break the rule {rule}")


def build_parts(params: dict[str, float]) -> dict[str, list[Part]]:
    """Every link's parts (meshes [m] in the link frame, left fin at rest), keyed by link name."""
    p = params
    _check(p)
    asa = p["asa_density"] * p["asa_fill"]
    steel = p["steel_density"]
    r_hub, r_shaft = p["hub_diameter"] / 2, p["shaft_diameter"] / 2
    r_rod, r_sleeve = p["rod_diameter"] / 2, p["sleeve_diameter"] / 2
    r_ball, r_housing = p["ball_diameter"] / 2, p["ball_housing_diameter"] / 2
    L2, L5, d_sleeve = p["L2"], p["L5"], p["sleeve_diameter"]
    half_hub = p["hub_length"] / 2

    def servo(x: float) -> Solid:
        hx, hz = p["servo_height"] / 2, p["servo_width"] / 2
        return _box((x - hx, -r_hub - p["servo_length"], -hz), (x + hx, -r_hub, hz))

    hub = _tube("x", -half_hub, half_hub, r_hub, r_shaft)
    rear_sleeve_end = p["rear_sleeve_end"] * L5
    return {
        "fin_base": [Part("servo_I", servo(0.0), p["servo_density"]),
                     Part("servo_V", servo(-p["l0"]), p["servo_density"]),
                     Part("shaft", _tube("x", -p["l0"], 0.0, r_shaft), steel)],
        "lateral_link": [Part("hub", hub, asa),
                         Part("foil", _foil(p, r_hub, p["L1"]), asa)],
        "connector_sleeve": [Part("boss", _tube("y", -d_sleeve, 0.0, r_sleeve), asa),
                             Part("sleeve", _tube("x", -p["connector_sleeve_end"] * L2, -r_sleeve,
                                                  r_sleeve, r_rod), asa)],
        "connector": [Part("rod", _tube("x", -(L2 - r_ball), -p["connector_rod_start"] * L2,
                                        r_rod), steel),
                      Part("ball", _sphere((-L2, 0.0, 0.0), r_ball), steel)],
        "rear_crank": [Part("hub", hub, asa),
                       Part("sleeve", _tube("y", r_hub, rear_sleeve_end, r_sleeve, r_rod), asa)],
        "rear_slide": [Part("collar", _tube("y", rear_sleeve_end, rear_sleeve_end + d_sleeve,
                                            r_sleeve, r_rod), steel)],
        "rear_link": [Part("rod", _tube("y", p["rear_rod_start"] * L5, L5 - r_housing, r_rod),
                           steel),
                      Part("housing", _sphere((0.0, L5, 0.0), r_housing, r_ball), steel)],
        "compliant_1": _sheet(p, p["H1"]),
        "compliant_2": _sheet(p, p["H2"]),
        "compliant_3": [*_sheet(p, p["H3_petg"]),
                        Part("tip_plate", _tip_plate(p), p["carbon_density"])],
    }


def link_mesh(parts: list[Part]) -> trimesh.Trimesh:
    """A link's parts as one mesh (separate closed bodies, no boolean union)."""
    return _concatenate([part.solid for part in parts])


def mirror(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """The mesh reflected through the x-z plane (y -> -y), re-wound so its normals point out."""
    return trimesh.Trimesh(mesh.vertices * [1.0, -1.0, 1.0] + 0.0, mesh.faces[:, ::-1],
                           process=False)


def write_meshes(params: dict[str, float], out_dir: Path) -> list[Path]:
    """Write ``out_dir/{left,right}/<link>.stl`` (binary STL, deterministic bytes); return them."""
    written = []
    for link, parts in build_parts(params).items():
        mesh = link_mesh(parts)
        for side, side_mesh in (("left", mesh), ("right", mirror(mesh))):
            path = Path(out_dir) / side / f"{link}.stl"
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(export_stl(side_mesh))
            written.append(path)
    return written


def body_hull_mesh(params: dict[str, float]) -> trimesh.Trimesh:
    """The robot's body hull (urdf/manta.urdf.xacro): a box of the ``body_half_*`` extents,
    centred on base_link [m]."""
    half = np.array([params["body_half_length"], params["body_half_width"],
                     params["body_half_height"]])
    if not np.all(half > 0.0):
        raise FinValueError(f"the body hull's half extents {half.tolist()} m must be > 0")
    box = _box(tuple(-half), tuple(half))
    return trimesh.Trimesh(box.vertices, box.faces, process=False)


def write_body_mesh(params: dict[str, float], out_dir: Path) -> Path:
    """Write ``out_dir/body/hull.stl`` (binary STL, deterministic bytes); return its path."""
    path = Path(out_dir) / "body" / "hull.stl"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(export_stl(body_hull_mesh(params)))
    return path
