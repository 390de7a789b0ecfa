"""Boxes that bound a link's collision shapes: what the body clearance checks (no mesh needed)."""

from __future__ import annotations

import numpy as np

#: The 8 corners of the unit box [-1, 1]³.
_CORNERS = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], dtype=float)


_EYE = np.eye(3).tolist()


def bounding_corners(shapes: list[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> np.ndarray:
    """The 8 corners (8, 3) of the axis-aligned box bounding ``shapes``, each (origin (3,),
    rotation (3, 3), half extents (3,) of its own bounding box) [m]."""
    plain = [(xyz, half) for xyz, R, half in shapes if R.tolist() == _EYE]
    turned = [(_CORNERS * half) @ R.T + xyz for xyz, R, half in shapes if R.tolist() != _EYE]
    if plain:  # unrotated boxes, all at once (the same values as through the identity)
        xyz, half = (np.array(a) for a in zip(*plain))
        turned.append((_CORNERS[None] * half[:, None] + xyz[:, None]).reshape(-1, 3))
    pts = np.vstack(turned)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return np.where(_CORNERS > 0, hi, lo)
