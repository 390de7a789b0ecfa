"""Checks on the viewer's inputs (a bad value raises FinValueError naming it, its value and its
valid range) and small conversions shared by the viz modules."""

from __future__ import annotations

import re

import numpy as np

from ..errors import FinValueError
from ..validation import positive_number

_NAME = re.compile(r"^[A-Za-z0-9_\-]+(/[A-Za-z0-9_\-]+)*$")


def check_name(name: object, what: str = "name") -> str:
    """A scene path such as ``"fin"`` or ``"fin/tip_trace"`` (letters, digits, ``_ - /``)."""
    if not isinstance(name, str) or not _NAME.match(name):
        raise FinValueError(f"{what} = {name!r} must be a scene path of letters, digits, '_' and "
                            f"'-', parts separated by '/' (e.g. 'fin/tip_trace')")
    return name


def check_vector3(name: str, value: object) -> np.ndarray:
    """``value`` as a finite float array of shape (3,)."""
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise FinValueError(f"{name} must be 3 numbers, got {value!r}") from None
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise FinValueError(f"{name} = {value!r} must be 3 finite numbers (x, y, z)")
    return v


def translation(offset: np.ndarray) -> np.ndarray:
    """The 4x4 homogeneous transform of a pure translation [m]."""
    T = np.eye(4)
    T[:3, 3] = offset
    return T


def check_points(name: str, points: object, min_count: int = 1) -> np.ndarray:
    """``points`` as a finite float array of shape (N, 3), N >= ``min_count`` [m]."""
    try:
        p = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise FinValueError(f"{name} must be an (N, 3) array of numbers [m], got "
                            f"{type(points).__name__}") from None
    if p.ndim != 2 or p.shape[1] != 3 or p.shape[0] < min_count:
        raise FinValueError(f"{name} must have shape (N, 3) with N >= {min_count} [m], "
                            f"got shape {p.shape}")
    bad = np.flatnonzero(~np.all(np.isfinite(p), axis=1))
    if bad.size:
        raise FinValueError(f"{name}[{bad[0]}] = {p[bad[0]].tolist()} is not finite")
    return p


def check_rgb(name: str, color: object) -> np.ndarray:
    """One colour: 3 floats in [0, 1]."""
    try:
        c = np.asarray(color, dtype=float)
    except (TypeError, ValueError):
        raise FinValueError(f"{name} must be 3 floats in [0, 1] (r, g, b), got {color!r}") \
            from None
    if c.shape != (3,) or not np.all(np.isfinite(c)) or np.any((c < 0) | (c > 1)):
        raise FinValueError(f"{name} = {color!r} must be 3 floats in [0, 1] (r, g, b)")
    return c


def check_colors(name: str, colors: object, n: int) -> np.ndarray:
    """Per-point colours: shape (n, 3), every value in [0, 1]."""
    try:
        c = np.asarray(colors, dtype=float)
    except (TypeError, ValueError):
        raise FinValueError(f"{name} must be an (N, 3) array of floats in [0, 1], got "
                            f"{type(colors).__name__}") from None
    if c.shape != (n, 3):
        raise FinValueError(f"{name} must have shape ({n}, 3), one RGB row per point, "
                            f"got shape {c.shape}")
    bad = np.flatnonzero(~np.all(np.isfinite(c) & (c >= 0) & (c <= 1), axis=1))
    if bad.size:
        raise FinValueError(f"{name}[{bad[0]}] = {c[bad[0]].tolist()} must lie in [0, 1]")
    return c


def color_int(rgb: np.ndarray) -> int:
    """RGB floats in [0, 1] as three.js's 0xRRGGBB integer."""
    r, g, b = (int(round(float(v) * 255)) for v in rgb[:3])
    return (r << 16) | (g << 8) | b


def check_positive(name: str, value: object, unit: str) -> float:
    """A finite number > 0 (in ``unit``)."""
    return positive_number(name, value, unit)
