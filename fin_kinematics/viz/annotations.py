"""The picture's key: labelled axes, a scale bar, the time stamp and a colour key of the links.

Everything is drawn into the scene (meshcat has no overlay), under ``annotations/``, laid out in
pixels of the camera's picture and placed in the plane through the camera's target, facing the
camera: so the same key appears in the live viewer, the HTML page and the PNG. The camera is fitted
with a strip free on the right (the colour key and the time stamp) and at the bottom (the axes and
the scale bar), see :func:`fin_kinematics.viz.camera.frame`'s ``insets``.

- axes: arrows along the scene's x (forward, along the motor axis), y (toward the left fin's tip)
  and z (up), 70 px long at the target's depth, labelled;
- scale bar: a round length (10, 20, 50, 100, 200 or 500 mm) true at the target's depth;
- time stamp: ``t = 1.00 s`` for a still moment of a trajectory; in an animation one label per
  0.1 s, shown in turn by the animation itself (a ``.visible`` track), so the page's clock and the
  label agree; the live viewer's :meth:`Viewer.play` rewrites it as it plays;
- colour key: one swatch per link colour of the drawn fins, named after the links, and the tip
  trace's colour.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import meshcat.geometry as mg
import numpy as np

from .camera import Camera
from .checks import color_int, translation
from .label import _TexturedRectangle, label_object

ROOT = "annotations"
#: The free strips the camera leaves for the key: a share of the width (right), of the height
#: (bottom).
INSETS = (0.24, 0.12)
TEXT = (0.1, 0.1, 0.12)
AXIS_COLORS = {"x": (0.85, 0.15, 0.15), "y": (0.10, 0.60, 0.20), "z": (0.15, 0.35, 0.85)}
AXIS_LABELS = {"x": "x forward", "y": "y tip", "z": "z up"}
TIME_STEP = 0.1  # s, resolution of an animation's time stamp
_REF_HEIGHT = 1000.0  # px, the reference picture the layout is written for

#: Names of the links in the colour key (the URDF's link names -> words), in key order.
LINK_WORDS = {
    "lateral_link": "lateral link (joint I)",
    "rear_crank": "rear crank (joint V)",
    "connector_sleeve": "connector, rear link (II-IV)",
    "connector": "connector, rear link (II-IV)",
    "rear_slide": "connector, rear link (II-IV)",
    "rear_link": "connector, rear link (II-IV)",
    "compliant_1": "compliant joint VI (PETG)",
    "compliant_2": "compliant joint VI (PETG)",
    "compliant_3": "fin tip (carbon fibre)",
    "fin_base": "servos I and V",
    "base_link": "body hull",  # the manta robot's (urdf/manta.urdf)
}


@dataclass(frozen=True)
class Layout:
    """Pixel -> scene mapping of a picture of ``aspect`` (width / height) seen by ``camera``, at
    the depth of the camera's target; pixel units of a 1000-pixel-high picture."""

    camera: Camera
    aspect: float

    @property
    def width(self) -> float:
        return _REF_HEIGHT * self.aspect

    @property
    def depth(self) -> float:
        return float(np.linalg.norm(self.camera.target - self.camera.position))

    @property
    def focal(self) -> float:
        return 0.5 * _REF_HEIGHT / math.tan(math.radians(self.camera.fov) / 2)

    def metres(self, pixels: float) -> float:
        """A length on the picture [px] as a length at the target's depth [m]."""
        return pixels * self.depth / self.focal

    def point(self, u: float, v: float) -> np.ndarray:
        """The scene point [m] at pixel (u right, v down) and the target's depth."""
        right, up, forward = self.camera.basis()
        s = self.depth / self.focal
        return (self.camera.position + self.depth * forward + (u - 0.5 * self.width) * s * right
                - (v - 0.5 * _REF_HEIGHT) * s * up)


def key_entries(drawings, trace: bool) -> list[tuple[str, tuple[float, float, float]]]:
    """(words, RGB) per distinct link colour of ``drawings`` (FinDrawing), in the order of
    :data:`LINK_WORDS`, and the tip trace's colour if ``trace``."""
    from .viewer import TRACE_COLOR

    found: dict[tuple, list[str]] = {}
    for d in drawings:
        for g in d.geometry.geometryObjects:
            link = g.name.rsplit("_", 1)[0]
            if d.fin.prefix and link.startswith(d.fin.prefix):
                link = link[len(d.fin.prefix):]
            elif link not in LINK_WORDS and "_" in link and link.split("_", 1)[1] in LINK_WORDS:
                link = link.split("_", 1)[1]  # the robot's other fin (another prefix)
            rgb = tuple(round(float(c), 3) for c in g.meshColor[:3])
            words = LINK_WORDS.get(link, link.replace("_", " "))
            found.setdefault(rgb, [])
            if words not in found[rgb]:
                found[rgb].append(words)
    order = list(dict.fromkeys(LINK_WORDS.values()))
    rank = {w: i for i, w in enumerate(order)}
    entries = sorted(((" / ".join(ws), rgb) for rgb, ws in found.items()),
                     key=lambda e: min(rank.get(w, len(order)) for w in e[0].split(" / ")))
    if trace:
        entries.append(("tip trace", tuple(TRACE_COLOR)))
    return entries


def _text(vis, path: str, layout: Layout, text: str, u: float, v: float, px: float,
          anchor: str = "left", color=TEXT) -> None:
    right, up, _ = layout.camera.basis()
    h = layout.metres(px)
    obj, corners = label_object(text, h, color=color, right=right, up=up)
    width = float(np.linalg.norm(corners[1] - corners[0]))
    centre = layout.point(u, v)
    if anchor == "left":
        centre = centre + 0.5 * width * right
    elif anchor == "right":
        centre = centre - 0.5 * width * right
    vis[path].set_object(obj)
    vis[path].set_transform(translation(centre))


def _quad(vis, path: str, corners: np.ndarray, color) -> None:
    material = mg.MeshBasicMaterial(color=color_int(np.asarray(color, dtype=float)))
    vis[path].set_object(mg.Mesh(_TexturedRectangle(corners), material))


def _rect(vis, path: str, layout: Layout, u0: float, v0: float, u1: float, v1: float,
          color) -> None:
    """A filled rectangle between pixels (u0, v0) top-left and (u1, v1) bottom-right."""
    corners = np.array([layout.point(u0, v1), layout.point(u1, v1), layout.point(u1, v0),
                        layout.point(u0, v0)])
    _quad(vis, path, corners, color)


def scale_length(layout: Layout, target_px: float = 160.0) -> float:
    """The round length [m] whose bar is nearest to ``target_px`` long on the picture."""
    options = (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0)
    return min(options, key=lambda m: abs(math.log(m / layout.metres(target_px))))


def draw_axes(vis, layout: Layout, labels: dict | None = None) -> None:
    """Arrows along x, y, z from a point at the bottom-left of the picture, labelled
    (:data:`AXIS_LABELS`, the fin's, unless ``labels`` says otherwise)."""
    labels = {**AXIS_LABELS, **(labels or {})}
    from .shapes import polyline_object

    origin = layout.point(0.08 * layout.width, _REF_HEIGHT - 0.12 * _REF_HEIGHT)
    length = layout.metres(70)
    radius = layout.metres(2.5)
    right, up, _ = layout.camera.basis()
    for i, axis in enumerate("xyz"):
        d = np.eye(3)[i]
        tip = origin + length * d
        color = AXIS_COLORS[axis]
        vis[f"{ROOT}/axes/{axis}"].set_object(polyline_object(np.array([origin, tip]), color,
                                                              radius))
        # the label beyond the arrow's tip, pushed out along the arrow's direction on the picture
        on_picture = np.array([d @ right, d @ up])
        n = np.linalg.norm(on_picture)
        push = on_picture / n if n > 0.2 else np.array([0.7, -0.7])
        h = layout.metres(27)
        obj, corners = label_object(labels[axis], h, color=color, right=right, up=up)
        half_w = 0.5 * float(np.linalg.norm(corners[1] - corners[0]))
        where = tip + (push[0] * (half_w + layout.metres(6))) * right \
            + (push[1] * (0.5 * h + layout.metres(6))) * up
        if n <= 0.2:  # pointing at the camera: put the label beside the origin
            where = origin + (half_w + layout.metres(10)) * right - layout.metres(18) * up
        vis[f"{ROOT}/axes/{axis}_label"].set_object(obj)
        vis[f"{ROOT}/axes/{axis}_label"].set_transform(translation(where))


def draw_scale_bar(vis, layout: Layout) -> float:
    """A bar of a round length true at the target's depth, at the bottom of the picture;
    returns its length [m]."""
    metres = scale_length(layout)
    px = metres * layout.focal / layout.depth
    u0 = 0.30 * layout.width
    v = _REF_HEIGHT - 0.055 * _REF_HEIGHT
    _rect(vis, f"{ROOT}/scale/bar", layout, u0, v - 4, u0 + px, v + 4, TEXT)
    for side, u in (("left", u0), ("right", u0 + px)):
        _rect(vis, f"{ROOT}/scale/tick_{side}", layout, u - 2, v - 14, u + 2, v + 14, TEXT)
    _text(vis, f"{ROOT}/scale/label", layout, f"{metres * 1000:g} mm", u0 + px + 14, v, 26)
    return metres


def draw_key(vis, layout: Layout, entries) -> None:
    """The colour key in the right strip: a swatch and words per entry."""
    u0 = layout.width * (1 - INSETS[0]) + 16
    v = 150.0
    _text(vis, f"{ROOT}/key/title", layout, "colours", u0, v, 28)
    for i, (words, rgb) in enumerate(entries):
        v += 44
        _rect(vis, f"{ROOT}/key/swatch_{i}", layout, u0, v - 13, u0 + 26, v + 13, rgb)
        _text(vis, f"{ROOT}/key/text_{i}", layout, words, u0 + 36, v, 27)


def draw_colorbar(vis, layout: Layout, title: str, lo: float, hi: float, cmap: str = "viridis",
                  top: float = 520.0, unit: str = "deg") -> None:
    """A vertical colour bar in the right strip, from ``lo`` (bottom) to ``hi`` (top), for
    points coloured by ``cmap`` over [lo, hi]."""
    import matplotlib

    colormap = matplotlib.colormaps[cmap]
    u0 = layout.width * (1 - INSETS[0]) + 16
    _text(vis, f"{ROOT}/colorbar/title", layout, title, u0, top, 27)
    n, h = 24, 10.0
    y0 = top + 30
    for i in range(n):
        rgb = colormap(1.0 - (i + 0.5) / n)[:3]
        _rect(vis, f"{ROOT}/colorbar/cell_{i:02d}", layout, u0, y0 + i * h, u0 + 26,
              y0 + (i + 1) * h, rgb)
    for j, (value, v) in enumerate(((hi, y0), (0.5 * (lo + hi), y0 + n * h / 2),
                                     (lo, y0 + n * h))):
        _text(vis, f"{ROOT}/colorbar/tick_{j}", layout, f"{value:+.0f} {unit}", u0 + 36, v, 24)


def time_text(t: float) -> str:
    return f"t = {t:.2f} s"


def draw_time(vis, layout: Layout, t: float, path: str = f"{ROOT}/time/now") -> None:
    """The time stamp ``t`` [s] at the top of the right strip."""
    u0 = layout.width * (1 - INSETS[0]) + 16
    _text(vis, path, layout, time_text(t), u0, 80, 40)


def draw_time_steps(vis, layout: Layout, duration: float, step: float = TIME_STEP
                    ) -> list[tuple[str, float]]:
    """One time-stamp label per ``step`` [s] (default :data:`TIME_STEP`) over ``duration`` [s],
    all hidden but the first; returns (path, start time) per label, for :func:`time_tracks`."""
    n = int(math.floor(duration / step + 1e-9)) + 1
    out = []
    for k in range(n):
        path = f"{ROOT}/time/step_{k:04d}"
        u0 = layout.width * (1 - INSETS[0]) + 16
        _text(vis, path, layout, f"t = {k * step:.1f} s", u0, 80, 40)
        vis[path].set_property("visible", k == 0)
        out.append((path, k * step))
    return out


def time_tracks(anim, vis, steps: list[tuple[str, float]], duration: float) -> None:
    """Add to ``anim`` a ``.visible`` track per time-stamp label: shown from its start time to
    the next label's; every track ends at ``duration`` [s], so all clips loop together."""
    for k, (path, start) in enumerate(steps):
        end = steps[k + 1][1] if k + 1 < len(steps) else None
        keys = [(0.0, k == 0)]
        if start > 0:
            keys.append((start, True))
        if end is not None:
            keys.append((end, False))
        if keys[-1][0] < duration:
            keys.append((duration, end is None))
        for time, shown in keys:
            with anim.at_frame(vis, time) as frame:
                frame[path].set_property("visible", "boolean", bool(shown))
