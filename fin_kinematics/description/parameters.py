"""The fin's design parameters, read from ``urdf/fin_parameters.xacro`` (the one source of truth).

Keys are the xacro names without their ``fin_`` prefix (``L1``, ``dz4_max``, ...); values are SI
(m, rad, kg/m^3).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

from ..errors import FinValueError
from ..paths import PARAMETERS_PATH

_XACRO_NS = "{http://www.ros.org/wiki/xacro}"
PREFIX = "fin_"

#: Parameters that are lengths and must be strictly positive.
POSITIVE = ("l0", "L1", "L2", "L5", "H1", "H2", "H3", "lateral_chord", "petg_thickness",
            "tip_chord", "tip_thickness", "asa_density", "petg_density", "carbon_density",
            "steel_density", "servo_density", "asa_fill", "dz3_max", "dz4_max", "theta_max",
            "psi_max", "ball_tilt_max", "theta_2_max")


def default_parameters(path: Path = PARAMETERS_PATH) -> dict[str, float]:
    """All defaults of ``fin_parameters.xacro`` as ``{name: value}`` (SI units)."""
    root = ET.parse(path).getroot()
    out: dict[str, float] = {}
    for prop in root.iter(f"{_XACRO_NS}property"):
        name = prop.attrib["name"]
        if name.startswith(PREFIX):
            out[name[len(PREFIX):]] = float(prop.attrib["value"])
    return out


def resolve_parameters(overrides: dict[str, float] | None = None) -> dict[str, float]:
    """Defaults updated with ``overrides``; unknown names and non-finite or non-positive values
    (where a positive one is needed) raise :class:`FinValueError` naming the parameter."""
    params = default_parameters()
    for name, value in (overrides or {}).items():
        if name not in params:
            raise FinValueError(
                f"unknown fin parameter {name!r}; valid names: {', '.join(sorted(params))}")
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise FinValueError(f"fin parameter {name} = {value!r} is not a number") from None
        if not math.isfinite(value):
            raise FinValueError(f"fin parameter {name} = {value} must be finite")
        if name in POSITIVE and value <= 0.0:
            raise FinValueError(f"fin parameter {name} = {value} must be > 0")
        params[name] = value
    return params
