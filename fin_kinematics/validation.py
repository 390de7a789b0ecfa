"""Checks on user input: a bad value raises :class:`FinValueError` naming it, its value and range."""

from __future__ import annotations

import math
import numbers

from .errors import FinValueError


def finite_number(name: str, value: object, unit: str) -> float:
    """``value`` as a float; a bool, non-real, NaN or infinite value raises FinValueError."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        shape = getattr(value, "shape", None)
        what = f"an array of shape {shape}" if shape is not None else type(value).__name__
        raise FinValueError(f"{name} must be a real number{f' in {unit}' if unit else ''}, "
                            f"got {what}: {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise FinValueError(f"{name} = {v!r} is not finite: expected a finite real number"
                            f"{f' in {unit}' if unit else ''}")
    return v
