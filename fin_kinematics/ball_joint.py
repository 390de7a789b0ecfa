"""The ball joint's tilt, and the rear link's free spin that relieves it.

The stud's axis :math:`u` is fixed in the connector (z axis of frame ``ball_n``); its rest direction
:math:`b` is fixed in the rear link (z axis of ``ball_m``). The tilt is the angle between them. The
rear link may spin freely about its own axis :math:`s` (joint IV is cylindrical), which turns
:math:`b` about :math:`s`; the least tilt over all spins is the difference of the two directions'
polar angles about :math:`s`:

.. math::  \\tau_{free} = |\\arccos(u \\cdot s) - \\arccos(b \\cdot s)|
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np


class Tilt(NamedTuple):
    tilt: float  # [rad], at the spin that minimises it (the spin is free)
    spin: float  # [rad], that spin, about s, relative to the rear link's current spin
    tilt_locked: float  # [rad], with the spin held where it is


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    # atan2 of |a x b| and a.b keeps full precision near 0 and pi
    return math.atan2(float(np.linalg.norm(np.cross(a, b))), float(a @ b))


def ball_tilt(u: np.ndarray, b: np.ndarray, s: np.ndarray | None) -> Tilt:
    """Tilt of the stud ``u`` against its rest direction ``b``, relieved by a spin about ``s``.

    All three are unit vectors in one frame; ``s`` is None when the rear link cannot spin.
    """
    locked = _angle(u, b)
    if s is None:
        return Tilt(locked, 0.0, locked)
    pu = u - (u @ s) * s
    pb = b - (b @ s) * s
    if np.linalg.norm(pu) < 1e-12 or np.linalg.norm(pb) < 1e-12:
        spin = 0.0  # one of them lies along the spin axis: spinning changes nothing
    else:
        spin = math.atan2(float(s @ np.cross(pb, pu)), float(pb @ pu))
    free = abs(_angle(u, s) - _angle(b, s))
    return Tilt(free, spin, locked)
