"""The ball joint's tilt, and the rear link's free spin that relieves it.

The stud's axis :math:`u` is fixed in the connector (z axis of frame ``ball_n``); its rest direction
:math:`b` is fixed in the rear link (z axis of ``ball_m``). The tilt is the angle between them. The
rear link may spin freely about its own axis :math:`s` (joint IV is cylindrical), which turns
:math:`b` about :math:`s`; the least tilt over all spins is the difference of the two directions'
polar angles about :math:`s`:

.. math::  \\tau_{free} = |\\arccos(u \\cdot s) - \\arccos(b \\cdot s)|

Computed on Python floats: this runs once per solved state, where numpy's per-call cost on
3-vectors would dominate.
"""

from __future__ import annotations

import math
from typing import NamedTuple, Sequence

Vector = Sequence[float]


class Tilt(NamedTuple):
    tilt: float  # [rad], at the spin that minimises it (the spin is free)
    spin: float  # [rad], that spin, about s, relative to the rear link's current spin
    tilt_locked: float  # [rad], with the spin held where it is


def _cross(a: Vector, b: Vector) -> tuple[float, float, float]:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a: Vector, b: Vector) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _angle(a: Vector, b: Vector) -> float:
    # atan2 of |a x b| and a.b keeps full precision near 0 and pi
    return math.atan2(math.sqrt(_dot(c := _cross(a, b), c)), _dot(a, b))


def ball_tilt(u: Vector, b: Vector, s: Vector | None) -> Tilt:
    """Tilt of the stud ``u`` against its rest direction ``b``, relieved by a spin about ``s``.

    All three are unit 3-vectors in one frame; ``s`` is None when the rear link cannot spin.
    """
    u, b = tuple(map(float, u)), tuple(map(float, b))
    locked = _angle(u, b)
    if s is None:
        return Tilt(locked, 0.0, locked)
    s = tuple(map(float, s))
    us, bs = _dot(u, s), _dot(b, s)
    pu = (u[0] - us * s[0], u[1] - us * s[1], u[2] - us * s[2])
    pb = (b[0] - bs * s[0], b[1] - bs * s[1], b[2] - bs * s[2])
    if _dot(pu, pu) < 1e-24 or _dot(pb, pb) < 1e-24:
        spin = 0.0  # one of them lies along the spin axis: spinning changes nothing
    else:
        spin = math.atan2(_dot(s, _cross(pb, pu)), _dot(pb, pu))
    free = abs(_angle(u, s) - _angle(b, s))
    return Tilt(free, spin, locked)
