"""Read what fin_kinematics needs from a fin URDF: the loop closure and the ball joint.

The closure is declared in the URDF itself (Drake's extension, ``<drake:ball_constraint>``), and the
ball joint's frames and tilt limit in ``<fin:ball_joint>``; nothing about the loop is a Python
constant.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from ..errors import DescriptionError

DRAKE_NS = "http://drake.mit.edu"
FIN_NS = "https://github.com/fin-kinematics"


@dataclass(frozen=True)
class BallConstraint:
    """The ball joint m = n closing the loop.

    Attributes:
        body_a, p_ap: the rear link's body and the ball centre in its frame [m] (Drake's A, P).
        body_b, p_bq: the connector's body and the ball centre in its frame [m] (Drake's B, Q).
        frame_m, frame_n: frames at the ball centre; their z axes are the stud's rest direction
            (fixed in the rear link) and the stud's axis (fixed in the connector).
        max_tilt: the ball joint's tilt limit [rad].
        spin_joint: the rear link's free spin about its own axis, or None.
    """

    body_a: str
    p_ap: np.ndarray
    body_b: str
    p_bq: np.ndarray
    frame_m: str
    frame_n: str
    max_tilt: float
    spin_joint: str | None


def _vector(elem: ET.Element | None, what: str) -> np.ndarray:
    if elem is None or "value" not in elem.attrib:
        raise DescriptionError(f"<drake:ball_constraint> lacks {what}")
    values = [float(v) for v in elem.attrib["value"].split()]
    if len(values) != 3:
        raise DescriptionError(f"{what} must have 3 values, got {elem.attrib['value']!r}")
    return np.array(values)


def read_ball_constraint(urdf_xml: str) -> BallConstraint:
    """Parse the (single) fin loop closure from URDF text."""
    root = ET.fromstring(urdf_xml)
    constraints = root.findall(f"{{{DRAKE_NS}}}ball_constraint")
    joints = root.findall(f"{{{FIN_NS}}}ball_joint")
    if len(constraints) != 1 or len(joints) != 1:
        raise DescriptionError(
            f"a fin URDF needs exactly one <drake:ball_constraint> and one <fin:ball_joint>, "
            f"found {len(constraints)} and {len(joints)}")
    c, j = constraints[0], joints[0]

    def body(tag: str) -> str:
        e = c.find(f"{{{DRAKE_NS}}}{tag}")
        if e is None or "name" not in e.attrib:
            raise DescriptionError(f"<drake:ball_constraint> lacks <drake:{tag} name=...>")
        return e.attrib["name"]

    return BallConstraint(
        body_a=body("ball_constraint_body_A"),
        p_ap=_vector(c.find(f"{{{DRAKE_NS}}}ball_constraint_p_AP"), "ball_constraint_p_AP"),
        body_b=body("ball_constraint_body_B"),
        p_bq=_vector(c.find(f"{{{DRAKE_NS}}}ball_constraint_p_BQ"), "ball_constraint_p_BQ"),
        frame_m=j.attrib["frame_m"],
        frame_n=j.attrib["frame_n"],
        max_tilt=float(j.attrib["max_tilt"]),
        spin_joint=j.attrib.get("spin_joint") or None,
    )
