"""The manta swimming, as a meshcat animation: the robot on its floating base, and its trail.

The input is a free-swimming run's samples (a :class:`~fin_kinematics.swim.swimmer.SwimRun`'s
``t``, ``position``, ``orientation`` and the fins' joints as configurations of the robot's model,
:meth:`Swimmer.robot_configurations`), world frame z up, SI. Keyframes are the run's own samples,
at most ``rate`` per second (:func:`~.animation.keyframe_indices`; at most :data:`MAX_KEYFRAMES`
in all). At each keyframe:

- the node ``manta`` carries the floating base's placement, base_link to world:
  T_b = (R(quaternion), position);
- each mesh ``manta/<geometry>`` carries its placement in base_link's frame, Pinocchio's forward
  kinematics of the robot's fixed-base model at the sample's joints
  (:meth:`FinDrawing.placements`); so a mesh's placement in the world is T_b · T_g, the floating
  robot's forward kinematics.

The trail is base_link's path through the keyframe samples (the path the animated body follows,
since the browser interpolates positions linearly between keyframes), a tube of one segment per
pair of consecutive keyframes; a segment is hidden until the key time of its end (a ``.visible``
track), so at every key time the trail is exactly the path swum so far. Fixed scale cues: a grid
of a round spacing under the lowest point the robot reaches, a start marker, and the picture's
key (axes, scale bar, colours, the animation's clock; :mod:`.annotations`). The camera frames the
whole path and the robot over the run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import meshcat.geometry as mg
import numpy as np
from meshcat.animation import Animation

from ..errors import FinValueError
from ..fin import Fin
from ..validation import finite_number
from . import annotations as notes
from .animation import key_placements, keyframe_indices
from .camera import Camera, frame
from .checks import check_positive, check_vector3, color_int, translation
from .fin_drawing import FinDrawing
from .shapes import polyline_object
from .viewer import FOV, Viewer

NAME = "manta"
TRAIL = "trail"
TRAIL_COLOR = (0.85, 0.12, 0.12)
START_COLOR = (0.10, 0.60, 0.20)
GRID_COLOR = (0.55, 0.58, 0.62)
#: The most keyframes of one animation (60 s of a run at 30 per second); a longer run is keyed
#: more sparsely.
MAX_KEYFRAMES = 1800
#: The clock's steps [s]: the finest that needs at most :data:`MAX_STAMPS` labels.
CLOCK_STEPS = (0.1, 1.0, 10.0, 60.0)
MAX_STAMPS = 300


def base_placement(position: np.ndarray, orientation: np.ndarray) -> np.ndarray:
    """The 4x4 placement of base_link in the world from its ``position`` [m] and its
    ``orientation``, a unit quaternion (x, y, z, w), body to world."""
    x, y, z, w = np.asarray(orientation, dtype=float) / np.linalg.norm(orientation)
    T = np.eye(4)
    T[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                 [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                 [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    T[:3, 3] = position
    return T


def swim_keys(t: np.ndarray, rate: float = 30.0) -> np.ndarray:
    """The keyframe samples of a run of times ``t`` [s]: at most ``rate`` per second and at most
    :data:`MAX_KEYFRAMES` in all."""
    rate = check_positive("rate", rate, "1/s")
    span = float(t[-1] - t[0])
    if span * rate > MAX_KEYFRAMES - 1:
        rate = (MAX_KEYFRAMES - 1) / span
    return keyframe_indices(t, rate)


def grid_spacing(span: float, most: int = 20) -> float:
    """The round spacing (1, 2 or 5 × 10^k m) that draws at most ``most`` cells over ``span``
    [m]."""
    k = math.floor(math.log10(max(span, 1e-3) / most))
    for s in (1.0, 2.0, 5.0, 10.0):
        if span / (s * 10.0 ** k) <= most:
            return s * 10.0 ** k
    return 10.0 ** (k + 1)  # pragma: no cover - the loop ends at 10


@dataclass
class SwimScene:
    """A swimming run in a :class:`Viewer`: ``viewer`` (save its page with
    :meth:`Viewer.save_html`, a picture with :meth:`Viewer.save_png`), the robot's ``drawing``,
    the ``animation`` sent (None for a still), the keyframe samples ``keys``, the trail's
    ``segments`` (scene path, first sample, last sample, the key time it appears [s]), the
    grid's ``spacing`` [m] and the animation's ``duration`` [s]."""

    viewer: Viewer
    drawing: FinDrawing
    animation: Animation | None
    keys: np.ndarray
    segments: list[tuple[str, int, int, float]]
    spacing: float
    duration: float


def _check_run(fin: Fin, t, position, orientation, q):
    t = np.asarray(t, dtype=float)
    n = t.size
    if t.ndim != 1 or n < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise FinValueError(f"t must be at least 2 increasing finite times [s], got shape "
                            f"{t.shape}")
    arrays = {}
    for name, value, cols in (("position", position, 3), ("orientation", orientation, 4),
                              ("q", q, fin.model.nq)):
        a = np.asarray(value, dtype=float)
        if a.shape != (n, cols) or not np.all(np.isfinite(a)):
            raise FinValueError(f"{name} must be ({n}, {cols}) finite numbers, one row per "
                                f"time, got shape {a.shape}")
        arrays[name] = a
    norms = np.linalg.norm(arrays["orientation"], axis=1)
    if np.any(np.abs(norms - 1.0) > 1e-6):
        i = int(np.argmax(np.abs(norms - 1.0)))
        raise FinValueError(f"orientation[{i}] has norm {norms[i]:.6g}: it must be a unit "
                            f"quaternion (x, y, z, w)")
    return t, arrays["position"], arrays["orientation"], arrays["q"]


def swim_scene(fin: Fin, t, position, orientation, q, *, rate: float = 30.0,
               at: float | None = None, trail_radius: float = 0.004, grid: bool = True,
               direction=None, aspect: float = 1.5, loop: bool = True) -> SwimScene:
    """The run's animation in a new offline :class:`Viewer` (see the module's text); with
    ``at`` [s], the still of the keyframe nearest that time instead (the robot there, the trail
    up to it, no animation: a picture that does not depend on the browser's clock).

    Args:
        fin: the robot's left fin (:attr:`Robot.left`; its model is the whole robot's).
        t (N,) [s]; position (N, 3) [m]; orientation (N, 4) quaternions (x, y, z, w) of
            base_link, world frame z up; q (N, nq): the joints as configurations of
            ``fin.model`` (:meth:`Swimmer.robot_configurations`).
        rate: keyframes per second at most; trail_radius [m]; grid: draw the grid under the path.
        direction: from the scene toward the camera (default: from the right of the body's
            heading at the end, a little behind and above, so x forward points right);
            aspect: width / height of the framed picture.
        loop: play forever (else once).
    """
    t, position, orientation, q = _check_run(fin, t, position, orientation, q)
    trail_radius = check_positive("trail_radius", trail_radius, "m")
    keys = swim_keys(t, rate)
    end = float(t[keys[-1]] - t[0])
    if at is not None:
        at = finite_number("at", at, "s")
        if not 0.0 <= at <= end:
            raise FinValueError(f"at = {at:g} s must lie in [0, {end:g}] s (the run)")
    viewer = Viewer()
    vis = viewer.vis
    drawing = viewer.add_fin(fin, NAME)
    bases = {int(i): base_placement(position[i], orientation[i]) for i in keys}
    # what the robot covers over the run, in the world
    picks = keys[np.unique(np.linspace(0, len(keys) - 1, 24).astype(int))]
    covered = np.vstack([drawing.mesh_vertices(q[i]) @ bases[int(i)][:3, :3].T
                         + bases[int(i)][:3, 3] for i in picks])
    extent = np.vstack([covered, position[keys]])
    low, high = extent.min(axis=0), extent.max(axis=0)
    spacing = grid_spacing(float(max(high[0] - low[0], high[1] - low[1])))
    if grid:
        _draw_grid(vis, low, high, spacing)
    vis["start"].set_object(mg.Sphere(2.5 * trail_radius),
                            mg.MeshLambertMaterial(color=color_int(np.array(START_COLOR))))
    vis["start"].set_transform(translation(position[0]))
    now = int(keys[0] if at is None else keys[np.argmin(np.abs(t[keys] - t[0] - at))])
    drawing.show(q[now])
    vis[NAME].set_transform(bases[now])
    segments = _draw_trail(vis, t, position, keys, trail_radius, now)
    heading = bases[int(keys[-1])][:2, 0]
    camera = frame(extent, _direction(heading, direction), fov=FOV, aspect=aspect,
                   insets=notes.INSETS)
    viewer.look(camera)
    layout = _draw_key(vis, camera, aspect, drawing, spacing)
    if at is not None:
        notes.draw_time(vis, layout, float(t[now] - t[0]))
        return SwimScene(viewer, drawing, None, keys, segments, spacing, end)
    anim = Animation(default_framerate=1)
    for i in keys:
        with anim.at_frame(vis, float(t[i] - t[0])) as f:
            f[NAME].set_transform(bases[int(i)])
    key_placements(anim, vis, drawing, t, q, keys)
    for seg, _, _, shown in segments:
        for time, visible in ((0.0, False), (shown, True), (end, True)):
            with anim.at_frame(vis, time) as f:
                f[seg].set_property("visible", "boolean", visible)
    step = next((s for s in CLOCK_STEPS if end / s <= MAX_STAMPS), CLOCK_STEPS[-1])
    steps = notes.draw_time_steps(vis, layout, end, step)
    notes.time_tracks(anim, vis, steps, end)
    vis.set_animation(anim, play=True, repetitions=math.inf if loop else 1)
    return SwimScene(viewer, drawing, anim, keys, segments, spacing, end)


def _direction(heading: np.ndarray, direction) -> np.ndarray:
    """From the scene toward the camera: given, or from the right of the horizontal ``heading``
    (the body's x), a little behind it and above."""
    if direction is not None:
        d = check_vector3("direction", direction)
        if np.linalg.norm(d) == 0:
            raise FinValueError("direction must not be zero")
        return d
    n = np.linalg.norm(heading)
    u = heading / n if n > 1e-6 else np.array([1.0, 0.0])
    return np.array([u[1] - 0.6 * u[0], -u[0] - 0.6 * u[1], 0.8])


def _draw_grid(vis, low: np.ndarray, high: np.ndarray, spacing: float) -> None:
    """Lines every ``spacing`` [m] in the plane a little under ``low``'s z, over the box."""
    x0, y0 = (np.floor(low[:2] / spacing) - 1) * spacing
    x1, y1 = (np.ceil(high[:2] / spacing) + 1) * spacing
    z = low[2] - 0.1 * spacing
    xs = np.arange(x0, x1 + 0.5 * spacing, spacing)
    ys = np.arange(y0, y1 + 0.5 * spacing, spacing)
    pts = [p for x in xs for p in ((x, y0, z), (x, y1, z))] + \
        [p for y in ys for p in ((x0, y, z), (x1, y, z))]
    vis["grid"].set_object(mg.LineSegments(
        mg.PointsGeometry(np.asarray(pts, dtype=np.float32).T),
        mg.LineBasicMaterial(color=color_int(np.array(GRID_COLOR)))))


def _draw_trail(vis, t, position, keys, radius, now) -> list[tuple[str, int, int, float]]:
    """One tube segment per pair of consecutive keyframes, shown if it ends by sample ``now``
    (an animation shows each in turn)."""
    out = []
    for k, (i0, i1) in enumerate(zip(keys[:-1], keys[1:])):
        if np.linalg.norm(position[i1] - position[i0]) < 1e-9:
            continue  # the body did not move: nothing to draw
        seg = f"{TRAIL}/seg_{k:05d}"
        vis[seg].set_object(polyline_object(position[[i0, i1]], TRAIL_COLOR, radius))
        vis[seg].set_property("visible", bool(i1 <= now))
        out.append((seg, int(i0), int(i1), float(t[i1] - t[0])))
    return out


#: The world's axes as the key labels them (the robot starts heading along x, z up).
WORLD_AXES = {"x": "x (start heading)", "y": "y left", "z": "z up"}


def _draw_key(vis, camera: Camera, aspect, drawing, spacing) -> notes.Layout:
    """The picture's key (:mod:`.annotations`): axes, scale bar, colours; returns its layout
    (for the clock)."""
    layout = notes.Layout(camera, aspect)
    notes.draw_axes(vis, layout, WORLD_AXES)
    notes.draw_scale_bar(vis, layout)
    entries = notes.key_entries([drawing], False) + [
        ("path of the body", TRAIL_COLOR), ("start", START_COLOR),
        (f"grid {spacing * 1000:g} mm", GRID_COLOR)]
    notes.draw_key(vis, layout, entries)
    return layout
