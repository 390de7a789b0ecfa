"""A solved trajectory as a meshcat animation: one keyframe per chosen sample, each a closed loop.

The keyframes are the trajectory's own samples (each solved by Newton on the loop closure), picked
at most ``rate`` per second; nothing is re-interpolated in Python. Between keyframes the browser
interpolates each mesh's placement (position linearly, orientation by slerp), which opens the ball
joint slightly: under 0.1 mm for the paper's scenarios at 30 keyframes per second (tested). Key
times are in seconds from the trajectory's start (the clip's ``fps`` is 1).
"""

from __future__ import annotations

from typing import Mapping

import numpy as np
from meshcat.animation import Animation

from ..trajectory import Trajectory
from .checks import check_positive
from .fin_drawing import FinDrawing


def keyframe_indices(t: np.ndarray, rate: float) -> np.ndarray:
    """Indices of the samples of times ``t`` [s] nearest to a grid of ``rate`` per second,
    always including the first and the last sample."""
    rate = check_positive("rate", rate, "1/s")
    t = np.asarray(t, dtype=float)
    if t.size == 1:
        return np.array([0])
    n = max(int(np.floor((t[-1] - t[0]) * rate)) + 1, 2)
    grid = np.linspace(t[0], t[-1], n)
    idx = np.clip(np.searchsorted(t, grid), 1, t.size - 1)
    nearer = np.where(np.abs(t[idx - 1] - grid) <= np.abs(t[idx] - grid), idx - 1, idx)
    return np.unique(np.concatenate([[0], nearer, [t.size - 1]]))


def build_animation(vis, tracks: Mapping[str, tuple[FinDrawing, Trajectory]], rate: float = 30.0
                    ) -> Animation:
    """One meshcat :class:`Animation` playing every ``(drawing, trajectory)`` of ``tracks`` at
    once (a fin per entry), keyed at most ``rate`` times per second of each trajectory."""
    anim = Animation(default_framerate=1)
    for drawing, traj in tracks.values():
        key_placements(anim, vis, drawing, traj.t, traj.q, keyframe_indices(traj.t, rate))
    return anim


def key_placements(anim: Animation, vis, drawing: FinDrawing, t: np.ndarray, q: np.ndarray,
                   keys: np.ndarray) -> None:
    """Key in ``anim`` every mesh of ``drawing`` at the samples ``keys`` of times ``t`` [s] and
    configurations ``q`` (N, nq) of the drawing's model (key times from ``t[0]``)."""
    for i in keys:
        with anim.at_frame(vis, float(t[i] - t[0])) as frame:
            for path, T in drawing.placements(q[i]).items():
                frame[path].set_transform(T)
