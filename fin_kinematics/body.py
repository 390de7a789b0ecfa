"""The fin's clearance to the robot's body hull (the ``body_clearance`` limit).

The hull is the ``<fin:body_hull>`` box of the URDF, fixed to the fin's base. The parts checked
are those that move with theta_1 and the compliant joint alone: the lateral link and the three
PETG segments (the last with the carbon tip plate). Each is represented by the 8 corners of the
box that bounds its collision shapes; the fin tip is checked too. (The connector, rear crank and
rear link, on the closed loop's other joints, stay outboard of the motor axis while
|theta_1|, |theta_5| <= 90 deg.) The clearance is the smallest signed distance [m] of those 33
points to the hull: positive outside, negative inside (minus the depth of the deepest point).

Those links hang on the chain theta_1, psi_1, psi_2, psi_3 alone, so the clearance is a
function of theta_1 and Psi. When those four joints turn about axes parallel to the hull's x axis
(every fin of the xacro, either side), every point keeps its x and turns in the y-z plane, and the
clearance is computed from theta_1 and Psi with a few complex products (no forward kinematics);
that form is checked against Pinocchio's forward kinematics when built. Otherwise Pinocchio's
forward kinematics is used.

Units: m, rad; positions in the fin model's world frame (the base frame of the fin or robot).
"""

from __future__ import annotations

import cmath
import math
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

from .description.boxes import bounding_corners
from .description.urdf import BodyHull
from .errors import DescriptionError
from .threads import ThreadData

#: The links whose collision shapes' bounding boxes are checked, one per joint of CHAIN, and
#: the frame added to the last.
LINKS = ("lateral_link", "compliant_1", "compliant_2", "compliant_3")
LINK = LINKS[-1]
FRAME = "fin_tip"
#: The joints that carry it, root first (psi_2, psi_3 mimic psi_1: Psi = 3 psi_1).
CHAIN = ("theta_1", "psi_1", "psi_2", "psi_3")
#: The (theta_1, Psi) pairs [rad] at which the planar form is checked, drawn once.
_CHECK_PAIRS = np.random.default_rng(0).uniform(-3.0, 3.0, (16, 2))


def shape_corners(urdf_xml: str, link: str) -> np.ndarray:
    """The 8 corners (8, 3) of the axis-aligned box bounding ``link``'s collision shapes, in the
    link's frame [m] (boxes by their corners; cylinders and spheres by their bounding boxes)."""
    root = ET.fromstring(urdf_xml)
    elem = next((e for e in root.findall("link") if e.get("name") == link), None)
    if elem is None:
        raise DescriptionError(f"the URDF has no link {link!r}")
    shapes = []
    for c in elem.findall("collision"):
        origin = c.find("origin")
        xyz = np.array([float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None
                                           else "0 0 0").split()])
        rpy = origin.get("rpy") if origin is not None else None
        R = pin.rpy.rpyToMatrix(*[float(v) for v in rpy.split()]) if rpy else np.eye(3)
        shape = c.find("geometry")[0]
        if shape.tag == "box":
            half = 0.5 * np.array([float(v) for v in shape.get("size").split()])
        elif shape.tag == "cylinder":
            r, h = float(shape.get("radius")), float(shape.get("length"))
            half = np.array([r, r, 0.5 * h])
        elif shape.tag == "sphere":
            half = np.full(3, float(shape.get("radius")))
        else:
            raise DescriptionError(f"{link}: collision shape <{shape.tag}> is not a primitive")
        shapes.append((xyz, R, half))
    if not shapes:
        raise DescriptionError(f"link {link!r} has no collision shapes")
    return bounding_corners(shapes)


def signed_distance(points: np.ndarray, center: np.ndarray, rotation: np.ndarray,
                    half: np.ndarray) -> np.ndarray:
    """Signed distance [m] of points (..., 3) to a box (centre, rotation box -> world, half
    sizes): the distance to the box outside, minus the distance to its nearest face inside."""
    local = (np.asarray(points) - center) @ rotation
    d = np.abs(local) - half
    outside = np.linalg.norm(np.maximum(d, 0.0), axis=-1)
    return outside + np.minimum(d.max(axis=-1), 0.0)


def _mimics(urdf_xml: str) -> dict[str, tuple[str, float, float]]:
    """{joint: (mimicked joint, multiplier, offset)} of the URDF's <mimic> elements."""
    out = {}
    for j in ET.fromstring(urdf_xml).findall("joint"):
        m = j.find("mimic")
        if m is not None:
            out[j.get("name")] = (m.get("joint"), float(m.get("multiplier", 1.0)),
                                  float(m.get("offset", 0.0)))
    return out


class BodyClearance:
    """The clearance of one fin to its body hull, as a function of theta_1 and Psi.

    Args:
        model: the fin's Pinocchio model (``Fin.model``, mimic joints honoured).
        urdf_xml: the fin's URDF (for the links' collision shapes and the mimics); or None with
            ``corners`` ({link: (8, 3) corners bounding its collision shapes}), ``open_model``
            (the tree without mimics) and ``mimics`` ({joint: (mimicked, multiplier, offset)}).
        hull: the hull, read from ``<fin:body_hull>``.
        prefix: the fin's prefix.
        checks: the (theta_1, Psi) pairs at which the planar form is checked against Pinocchio's
            forward kinematics before it is used (a fin built from parameters has the xacro's
            tree, for which it holds: fewer suffice).
        data: the per-thread data of ``model`` to use (the fin's own, shared), else its own.
    """

    def __init__(self, model: pin.Model, urdf_xml: str | None, hull: BodyHull, prefix: str = "",
                 *, corners: dict[str, np.ndarray] | None = None,
                 open_model: pin.Model | None = None,
                 mimics: dict[str, tuple[str, float, float]] | None = None,
                 checks: int = 16, data: ThreadData | None = None):
        if urdf_xml is not None:
            corners = {prefix + n: shape_corners(urdf_xml, prefix + n) for n in LINKS}
            open_model = pin.buildModelFromXML(urdf_xml)  # without mimics: each joint's axis
            mimics = _mimics(urdf_xml)
        self.hull = hull
        self.model = model
        self._data = data or ThreadData(model)  # Pinocchio data per thread (the general path)
        if not model.existFrame(hull.link):
            raise DescriptionError(f"<fin:body_hull link={hull.link!r}>: no such link")
        base_id = model.getFrameId(hull.link)
        if model.frames[base_id].parentJoint != 0:
            raise DescriptionError(f"the body hull's link {hull.link!r} must be fixed to the "
                                   f"robot's base")
        base = model.frames[base_id].placement  # on the universe joint: its world placement
        self.rotation = base.rotation.copy()  # hull box -> world
        self.center = base.act(hull.center)
        self.half = hull.half_extents.copy()
        for n in (*LINKS, FRAME):
            if not model.existFrame(prefix + n):
                raise DescriptionError(f"the fin URDF has no frame {prefix + n!r}")
        f = model.frames[model.getFrameId(prefix + LINK)]
        tip = model.frames[model.getFrameId(prefix + FRAME)]
        if tip.parentJoint != f.parentJoint:
            raise DescriptionError(f"{prefix + FRAME!r} must be fixed to {prefix + LINK!r}")
        self.joint = int(f.parentJoint)
        chain, j = [], self.joint
        while j > 0:
            chain.append(model.names[j])
            j = model.parents[j]
        if chain[::-1] != [prefix + n for n in CHAIN]:
            raise DescriptionError(f"{prefix + LINK!r} must hang on the joints "
                                   f"{', '.join(prefix + n for n in CHAIN)}; found {chain[::-1]}")
        # the checked points, each in the frame of its link's parent joint (its moving frame):
        # per joint of CHAIN its link's 8 corners, the tip last
        points, joints = [], []
        corners_of = corners
        for k, (link, joint) in enumerate(zip(LINKS, CHAIN)):
            lf = model.frames[model.getFrameId(prefix + link)]
            if model.names[lf.parentJoint] != prefix + joint:
                raise DescriptionError(f"{prefix + link!r} must move with {prefix + joint!r}")
            corners = corners_of[prefix + link]
            points.append(corners @ lf.placement.rotation.T + lf.placement.translation)
            joints += [k] * len(corners)
        points.append(tip.placement.translation[None, :])
        joints.append(len(CHAIN) - 1)
        self.local_points = np.vstack(points)  # (33, 3) [m]
        self.point_joints = np.array(joints)  # each point's joint, an index into CHAIN
        ends = [len(points[0])]  # the points of joint k: a slice (the tip is the last joint's)
        for c in points[1:]:
            ends.append(ends[-1] + len(c))
        self._slices = [slice(a, b) for a, b in zip((0, *ends[:-2]), (*ends[:-2], ends[-1]))]
        self._joint_ids = [model.getJointId(prefix + n) for n in CHAIN]
        self._iq = {n: model.idx_qs[model.getJointId(prefix + n)] for n in ("theta_1", "psi_1")}
        self._quick = None
        self._planar = self._build_planar(open_model, mimics, prefix, checks)
        if self._planar is None:
            self._quick = None

    # -- the general path: Pinocchio's forward kinematics ----------------------------------------
    def points(self, theta_1: float, psi: float) -> np.ndarray:
        """The checked points in the world frame [m] (33, 3) at ``theta_1`` and bend ``psi``
        (the lateral link's, compliant_1's, compliant_2's, compliant_3's corners, the tip)."""
        q = pin.neutral(self.model)
        q[self._iq["theta_1"]] = theta_1
        q[self._iq["psi_1"]] = psi / 3.0
        data = self._data.get()
        pin.forwardKinematics(self.model, data, q)
        out = np.empty_like(self.local_points)
        oMi, local = data.oMi, self.local_points
        for sel, j in zip(self._slices, self._joint_ids):
            M = oMi[j]
            out[sel] = local[sel] @ M.rotation.T + M.translation
        return out

    def _general(self, theta_1: float, psi: float) -> float:
        return float(signed_distance(self.points(theta_1, psi), self.center, self.rotation,
                                     self.half).min())

    # -- the planar path -------------------------------------------------------------------------
    def _build_planar(self, open_model: pin.Model, mimics: dict, prefix: str, checks: int = 16):
        """(angle terms, offsets, points per joint, box) of the planar form, or None when it
        does not apply."""
        if self.rotation.tolist() != [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]:
            return None
        q0 = pin.neutral(open_model)
        terms, offsets, xs, x = [], [], [], 0.0
        for n in CHAIN:
            j = open_model.getJointId(prefix + n)
            jm = open_model.joints[j]
            jd = jm.createData()
            jm.calc(jd, q0)
            S = np.array(jd.S).ravel()
            P = open_model.jointPlacements[j]
            R, t = P.rotation, P.translation
            s = S.tolist()
            if not (all(abs(v) <= 1e-15 for v in s[:3]) and abs(abs(s[3]) - 1.0) < 1e-15
                    and all(abs(v) <= 1e-15 for v in s[4:]) and abs(R[0, 0] - 1.0) < 1e-15):
                return None  # not a turn about x
            phi = math.atan2(R[2, 1], R[1, 1])  # the placement's own turn about x
            sign = float(S[3])
            if n == "theta_1":
                term = (phi, sign, 0.0)  # angle = phi + sign theta_1
            else:
                src, mult, off = mimics.get(prefix + n, (prefix + "psi_1", 1.0, 0.0))
                if src != prefix + "psi_1":
                    return None
                term = (phi + sign * off, 0.0, sign * mult / 3.0)  # ... + sign (mult psi/3 + off)
            terms.append(term)
            offsets.append(complex(t[1], t[2]))
            x += t[0]
            xs.append(x)  # the joint frame's x [m]: every point keeps its x
        cy, cz, hy, hz = (float(self.center[1]), float(self.center[2]), float(self.half[1]),
                          float(self.half[2]))
        per_joint, discs = [], []
        cx, hx = float(self.center[0]), float(self.half[0])
        local = self.local_points.tolist()
        for k, sel in enumerate(self._slices):  # the points of joint k
            xk = float(xs[k])
            # corners that differ only in x share (y, z): keep the one nearer the hull in x
            best: dict[tuple[float, float], float] = {}
            for px, py, pz in local[sel]:
                d = abs(px + xk - cx) - hx  # constant along x: the excess over the hull's x
                best[(py, pz)] = min(d, best.get((py, pz), math.inf))
            points = tuple((complex(py, pz), d) for (py, pz), d in best.items())
            per_joint.append(points)
            # a disc around the points' centre holding them all, for the quick test in `clear`
            mid = sum(p for p, _ in points) / len(points)
            radius = max(abs(p - mid) for p, _ in points) * (1.0 + 1e-12)
            discs.append((mid, hy + radius, hz + radius, min(d for _, d in points)))
        planar = (tuple(terms), tuple(offsets), tuple(per_joint), (cy, cz, hy, hz))
        # the quick test: u = exp(i a theta_1), g = exp(i b Psi), when the three compliant
        # joints turn alike; each joint's disc centre follows from the one before
        (phi0, a0, _), *bends = terms
        if all(a == 0.0 and b == bends[0][2] for _, a, b in bends):
            steps = tuple((offsets[k], cmath.exp(1j * terms[k][0])) for k in range(1, len(CHAIN)))
            self._quick = (offsets[0], cmath.exp(1j * phi0), 1j * a0, 1j * bends[0][2], steps,
                           tuple(discs), cy, cz)
        self._planar = planar
        # the planar form against Pinocchio's kinematics
        pairs = _CHECK_PAIRS[:checks] if checks <= len(_CHECK_PAIRS) else \
            np.random.default_rng(0).uniform(-3.0, 3.0, (checks, 2))
        for theta_1, psi in pairs.tolist():
            if abs(self._fast(planar, theta_1, psi) - self._general(theta_1, psi)) > 1e-12:
                return None
        return planar

    @staticmethod
    def _fast(planar, theta_1: float, psi: float) -> float:
        cy, cz, hy, hz = planar[3]
        w = 0j
        angle = 0.0
        turn = 1 + 0j
        worst = math.inf
        for (phi, a, b), o, points in zip(*planar[:3]):
            w += turn * o  # the joint's origin, in the frame so far
            angle += phi + a * theta_1 + b * psi
            turn = cmath.exp(1j * angle)
            for p, dx in points:
                v = w + turn * p
                dy = abs(v.real - cy) - hy
                dz = abs(v.imag - cz) - hz
                if dx <= 0.0 and dy <= 0.0 and dz <= 0.0:
                    d = max(dx, dy, dz)
                else:
                    d = math.sqrt(max(dx, 0.0) ** 2 + max(dy, 0.0) ** 2 + max(dz, 0.0) ** 2)
                if d < worst:
                    worst = d
        return worst

    def clear(self, theta_1: float, psi: float, tolerance: float = 0.0) -> bool:
        """Whether ``clearance(theta_1, psi) >= -tolerance`` [m], i.e. no checked point lies
        deeper than ``tolerance`` inside the hull; a bounding disc per link skips the links far
        from it, quicker than computing the clearance."""
        quick = self._quick
        if quick is None:
            return self.clearance(theta_1, psi) >= -tolerance
        w, turn, ia, ib, steps, discs, cy, cz = quick
        hy, hz = self._planar[3][2:]
        turn = turn * cmath.exp(ia * theta_1)
        g = cmath.exp(ib * psi)
        for k, ((mid, ry, rz, dx_min), points) in enumerate(zip(discs, self._planar[2])):
            if k:
                o, e = steps[k - 1]
                w = w + turn * o
                turn = turn * e * g
            if dx_min >= -tolerance:
                continue  # beside the hull along x
            v = w + turn * mid
            if abs(v.real - cy) > ry or abs(v.imag - cz) > rz:
                continue  # the link's disc misses the hull
            for p, dx in points:
                if dx < -tolerance:
                    v = w + turn * p
                    if abs(v.real - cy) - hy < -tolerance and abs(v.imag - cz) - hz < -tolerance:
                        return False
        return True

    @property
    def planar(self) -> bool:
        """Whether the clearance uses the planar form (else Pinocchio's forward kinematics)."""
        return self._planar is not None

    def clearance(self, theta_1: float, psi: float) -> float:
        """The smallest signed distance of the checked points to the hull [m] at ``theta_1`` and
        the compliant joint's total bend ``psi`` [rad]."""
        if self._planar is not None:
            return self._fast(self._planar, theta_1, psi)
        return self._general(theta_1, psi)

    def clearance_batch(self, theta_1, psi) -> np.ndarray:
        """:meth:`clearance` for arrays ``theta_1``, ``psi`` of one shape [rad] (vectorised)."""
        theta_1, psi = np.broadcast_arrays(np.asarray(theta_1, float), np.asarray(psi, float))
        if self._planar is None:
            return np.vectorize(self._general, otypes=[float])(theta_1, psi)
        terms, offsets, per_joint, (cy, cz, hy, hz) = self._planar
        angle = np.zeros(theta_1.shape)
        w = np.zeros(theta_1.shape, complex)
        turn = np.ones(theta_1.shape, complex)
        out = np.full(theta_1.shape, np.inf)
        for (phi, a, b), o, points in zip(terms, offsets, per_joint):
            w = w + turn * o
            angle = angle + phi + a * theta_1 + b * psi
            turn = np.exp(1j * angle)
            for p, dx in points:
                v = w + turn * p
                dy = np.abs(v.real - cy) - hy
                dz = np.abs(v.imag - cz) - hz
                outside = np.sqrt(max(dx, 0.0) ** 2 + np.maximum(dy, 0.0) ** 2
                                  + np.maximum(dz, 0.0) ** 2)
                d = outside + np.minimum(np.maximum(np.maximum(dy, dz), dx), 0.0)
                out = np.minimum(out, d)
        return out
