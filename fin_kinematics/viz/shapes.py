"""meshcat objects for data: a polyline (a thin line, or a tube of given radius) and a point cloud.

Points are (N, 3) arrays in metres in the frame of the scene node they are drawn under; colours are
RGB floats in 0..1.
"""

from __future__ import annotations

import meshcat.geometry as mg
import numpy as np

from ..errors import FinValueError
from .checks import check_colors, check_points, check_positive, check_rgb, color_int


def _distinct(points: np.ndarray) -> np.ndarray:
    """Drop points that repeat the previous one (zero-length segments)."""
    keep = np.ones(len(points), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(points, axis=0), axis=1) > 1e-12
    return points[keep]


def tube_mesh(points: np.ndarray, radius: float, sides: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (M, 3) and triangles (K, 3) of a tube of ``radius`` [m] along ``points``.

    Each point gets a ring of ``sides`` vertices in the plane normal to the local tangent; the
    rings' orientation is carried from point to point (parallel transport), so the tube does not
    twist.
    """
    p = _distinct(points)
    if len(p) < 2:
        raise FinValueError("a tube needs at least 2 distinct points")
    n = len(p)
    tangents = np.empty_like(p)
    tangents[0] = p[1] - p[0]
    tangents[-1] = p[-1] - p[-2]
    tangents[1:-1] = p[2:] - p[:-2]
    for i in range(n):  # a reversal gives a zero central difference: use the incoming segment
        if np.linalg.norm(tangents[i]) < 1e-12:
            tangents[i] = p[i] - p[i - 1]
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    # a first normal: any unit vector perpendicular to the first tangent
    axis = np.eye(3)[int(np.argmin(np.abs(tangents[0])))]
    normal = np.cross(tangents[0], axis)
    normal /= np.linalg.norm(normal)
    angles = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    rings = np.empty((n, sides, 3))
    for i in range(n):
        t = tangents[i]
        normal = normal - (normal @ t) * t
        norm = np.linalg.norm(normal)
        if norm < 1e-9:  # the tangent turned onto the old normal: restart the frame
            normal = np.cross(t, np.eye(3)[int(np.argmin(np.abs(t)))])
            norm = np.linalg.norm(normal)
        normal = normal / norm
        binormal = np.cross(t, normal)
        rings[i] = p[i] + radius * (np.cos(angles)[:, None] * normal
                                    + np.sin(angles)[:, None] * binormal)
    faces = []
    for i in range(n - 1):
        a, b = i * sides, (i + 1) * sides
        for k in range(sides):
            k1 = (k + 1) % sides
            faces.append((a + k, b + k, b + k1))
            faces.append((a + k, b + k1, a + k1))
    return rings.reshape(-1, 3), np.asarray(faces, dtype=np.uint32)


def polyline_object(points: object, color=(0.85, 0.1, 0.1), radius: float | None = None):
    """A meshcat object for a polyline through ``points`` (N, 3) [m].

    ``radius=None`` draws a 1-pixel line; a radius [m] draws a shaded tube, visible at any zoom.
    """
    p = check_points("points", points, min_count=2)
    c = color_int(check_rgb("color", color))
    if radius is None:
        return mg.Line(mg.PointsGeometry(p.T.astype(np.float32)), mg.LineBasicMaterial(color=c))
    vertices, faces = tube_mesh(p, check_positive("radius", radius, "m"))
    return mg.Mesh(mg.TriangularMeshGeometry(vertices.astype(np.float32), faces),
                   mg.MeshLambertMaterial(color=c))


def point_cloud_object(points: object, colors: object, size: float = 0.004):
    """A meshcat point cloud: ``points`` (N, 3) [m], ``colors`` (N, 3) in 0..1, ``size`` [m]."""
    p = check_points("points", points)
    c = check_colors("colors", colors, len(p))
    size = check_positive("size", size, "m")
    return mg.Points(mg.PointsGeometry(p.T.astype(np.float32), color=c.T.astype(np.float32)),
                     mg.PointsMaterial(size=float(size)))
