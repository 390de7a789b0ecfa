"""The fin's Pinocchio models straight from its design parameters: no xacro, no URDF text.

What ``urdf/fin.xacro`` computes from the parameters is computed here, in SI, for the LEFT fin
(``side="left"``) or mirrored through the x-z plane (``side="right"``, s = -1):

- joint placements: theta_5 at (-l0, 0, 0), theta_2 and psi_1 at (0, s L1, 0), psi_2 at
  (0, s H1, 0), psi_3 at (0, s H2, 0); the frames ball_n at (-L2, 0, 0) on the connector and
  ball_m at (0, s L5, 0) on the rear link, both turned by rpy (0, -pi/2, -s ball_mount_angle);
  fin_tip at (0, s H3, 0);
- joint limits: theta_1, theta_5 within +-theta_max, theta_2 +-theta_2_max, dz_3 in
  [0, dz3_max], dz_4 in [0, dz4_max], each psi_i +-psi_max / 3;
- each link's mass properties from its meshes (:func:`.inertials.link_inertials`, in memory);
- the ball joint (``<drake:ball_constraint>``, ``<fin:ball_joint>``), the body hull
  (``<fin:body_hull>``) and the bounding boxes of the collision shapes the body clearance checks.

The tree itself (joint names, types, axes, order, frames) is the xacro's: it is parsed once per
(prefix, side) from the packaged URDF (or the xacro rendered with those two args), and each
variant is a copy of it with its numbers set. ``tests/test_variant.py`` holds the result equal to
the xacro-rendered variant, joint by joint and inertia by inertia.

The manta robot (:func:`robot_models`, for :meth:`Robot.from_parameters
<fin_kinematics.robot.Robot.from_parameters>`) is the same for both fins at once on the tree of
``urdf/manta.urdf`` (parsed once, with and without mimics and on a free-flyer root): each fin's
numbers with joint I at (l0 / 2, ±(body_half_width + body_clearance), 0), as
``urdf/manta.urdf.xacro`` mounts it, and the hull's box inertia (``body_mass``, ``body_half_*``)
with both fin bases on the body. ``tests/test_robot.py`` holds it equal to the packaged manta
and to the manta xacro rendered with other parameters.

Parameters that are not xacro args (the part sizes of the collision shapes, the planform but
``tip_chord``) are read here from ``params``; the xacro renders them at their defaults.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Mapping, NamedTuple

import numpy as np
import pinocchio as pin

from ..errors import FinValueError
from .boxes import bounding_corners
from .inertials import Inertial, link_inertials
from .urdf import BallConstraint, BodyHull

#: The joint that carries each link (a link fixed to the base: "universe").
LINK_JOINT = {"fin_base": "universe", "lateral_link": "theta_1", "compliant_1": "psi_1",
              "compliant_2": "psi_2", "compliant_3": "psi_3", "connector_sleeve": "theta_2",
              "connector": "dz_3", "rear_crank": "theta_5", "rear_slide": "dz_4",
              "rear_link": "dz_4_spin"}
#: The links whose collision shapes the body clearance bounds (fin_kinematics.body.LINKS).
CLEARANCE_LINKS = ("lateral_link", "compliant_1", "compliant_2", "compliant_3")
_PI_2 = 1.5707963267948966  # the xacro's pi_2


class FinModels(NamedTuple):
    """What :class:`~fin_kinematics.fin.Fin` is built from (SI, the fin's own frames).

    Attributes:
        model: the open tree with the compliant coupling as mimic joints; open_model: the same
            without mimics (each psi_i its own joint); ball: the loop closure; hull: the body
            hull; corners: {link: (8, 3) corners of the box bounding its collision shapes, in
            the link frame} for :data:`CLEARANCE_LINKS`; mimics: {joint: (mimicked joint,
            multiplier, offset)}; inertials: the LEFT fin's link inertials.
    """

    model: pin.Model
    open_model: pin.Model
    ball: BallConstraint
    hull: BodyHull
    corners: dict[str, np.ndarray]
    mimics: dict[str, tuple[str, float, float]]
    inertials: dict[str, Inertial]


def clearance_shapes(p: Mapping[str, float], side: str = "left"
                     ) -> dict[str, list[tuple[np.ndarray, np.ndarray, np.ndarray]]]:
    """The collision shapes of :data:`CLEARANCE_LINKS` as ``urdf/fin.xacro`` places them
    (origin, rotation, half extents) [m], each in its link's frame."""
    s = 1.0 if side == "left" else -1.0
    gap = p["collision_gap"]
    r_hub, r_sleeve = p["hub_diameter"] / 2, p["sleeve_diameter"] / 2
    eye = np.eye(3)

    def box(x, y, z, sx, sy, sz):
        return np.array([x, s * y, z]), eye, 0.5 * np.array([sx, sy, sz])

    def sheet(a, b):
        return box(p["leading_edge"] - 0.5 * p["sheet_width"], 0.5 * (a + b), 0.0,
                   p["sheet_width"], b - a, p["petg_thickness"] + 2 * p["rib_size"])

    a, b = -0.5 * p["hub_length"], 0.5 * p["hub_length"]
    hub = (np.array([0.5 * (a + b), 0.0, 0.0]), pin.rpy.rpyToMatrix(0.0, _PI_2, 0.0),
           np.array([r_hub, r_hub, 0.5 * (b - a)]))
    y0, y1 = r_hub + gap, p["L1"] - p["sleeve_diameter"] - gap
    foil = box(p["leading_edge"] - 0.5 * p["lateral_chord"], 0.5 * (y0 + y1), 0.0,
               p["lateral_chord"], y1 - y0, 0.22 * p["lateral_chord"])
    n = int(p["tip_plate_boxes"])
    plate = []
    for i in range(n):
        y0 = p["H3_petg"] + (p["H3"] - p["H3_petg"]) * i / n
        y1 = p["H3_petg"] + (p["H3"] - p["H3_petg"]) * (i + 1) / n
        x_front = p["leading_edge"] * (1 - (i / n) ** 2)
        x_back = p["leading_edge"] * (1 - ((i + 1) / n) ** 2) - p["tip_chord"] * (1 - i / n) ** 0.5
        plate.append(box(0.5 * (x_front + x_back), 0.5 * (y0 + y1), 0.0, x_front - x_back,
                         y1 - y0, p["tip_thickness"]))
    return {"lateral_link": [hub, foil],
            "compliant_1": [sheet(r_sleeve + p["rib_size"] + gap, p["H1"] - 0.5 * gap)],
            "compliant_2": [sheet(0.5 * gap, p["H2"] - 0.5 * gap)],
            "compliant_3": [sheet(0.5 * gap, p["H3_petg"]), *plate]}


#: The joints whose placements, limits or inertias a variant sets, and the frames it places.
_JOINTS = ("theta_1", "theta_5", "theta_2", "dz_3", "dz_4", "psi_1", "psi_2", "psi_3",
           *(j for j in LINK_JOINT.values() if j != "universe"))
_FRAMES = ("fin_mount", "fin_base",
           *(f + k for f in ("fin_tip", "ball_n", "ball_m") for k in ("_joint", "")))


class _Tree(NamedTuple):
    """A template model and the ids a variant's numbers go to (looked up once)."""

    model: pin.Model
    joints: dict[str, int]
    frames: dict[str, int]


@lru_cache(maxsize=8)
def _template(prefix: str, side: str) -> tuple[_Tree, _Tree]:
    """The tree of the packaged fin with ``prefix`` and ``side``: (mimic model, open model)."""
    from ..paths import URDF_PATH
    if (prefix, side) == ("", "left"):
        text = URDF_PATH.read_text()
    else:
        from .xacro import render
        text = render({"prefix": prefix, "side": side})
    trees = []
    for model in (pin.buildModelFromXML(text, mimic=True), pin.buildModelFromXML(text)):
        trees.append(_Tree(model, {n: model.getJointId(prefix + n) for n in _JOINTS},
                           {n: model.getFrameId(prefix + n) for n in _FRAMES}))
    return trees[0], trees[1]


def _inertia(i: Inertial, s: float) -> pin.Inertia:
    """The link inertial as Pinocchio's, mirrored through the x-z plane when ``s`` = -1."""
    if s > 0:
        return pin.Inertia(i.mass, i.com, i.inertia)
    m = np.array([1.0, -1.0, 1.0])
    return pin.Inertia(i.mass, m * i.com, i.inertia * np.outer(m, m))


def _numbers(p: Mapping[str, float], s: float, mount: pin.SE3
             ) -> tuple[dict[str, pin.SE3], dict[str, pin.SE3], dict[str, tuple[float, float]]]:
    """(joint placements, frame placements, joint bounds) of design ``p`` on side ``s``."""
    eye = np.eye(3)
    joints = {"theta_1": mount, "theta_5": mount * pin.SE3(eye, np.array([-p["l0"], 0.0, 0.0]))}
    for joint, length in (("theta_2", p["L1"]), ("psi_1", p["L1"]), ("psi_2", p["H1"]),
                          ("psi_3", p["H2"])):
        joints[joint] = pin.SE3(eye, np.array([0.0, s * length, 0.0]))
    stud = pin.rpy.rpyToMatrix(0.0, -_PI_2, -s * p["ball_mount_angle"])
    frames = {"fin_mount": mount, "fin_base": mount}
    for frame, R, xyz in (("fin_tip", eye, (0.0, s * p["H3"], 0.0)),
                          ("ball_n", stud, (-p["L2"], 0.0, 0.0)),
                          ("ball_m", stud, (0.0, s * p["L5"], 0.0))):
        frames[frame + "_joint"] = frames[frame] = pin.SE3(R, np.array(xyz))
    bounds = {"theta_1": (-p["theta_max"], p["theta_max"]),
              "theta_5": (-p["theta_max"], p["theta_max"]),
              "theta_2": (-p["theta_2_max"], p["theta_2_max"]),
              "dz_3": (0.0, p["dz3_max"]), "dz_4": (0.0, p["dz4_max"]),
              **{n: (-p["psi_max"] / 3, p["psi_max"] / 3) for n in ("psi_1", "psi_2", "psi_3")}}
    return joints, frames, bounds


def _set_numbers(tree: _Tree, numbers, inertia: dict[str, pin.Inertia]) -> pin.Model:
    """A copy of the template ``tree``'s model with a variant's :func:`_numbers` and link
    inertias set."""
    model = tree.model.copy()
    model.inertias[0] = _apply_numbers(model, tree, numbers, inertia)
    return model


def _apply_numbers(model: pin.Model, tree: _Tree, numbers, inertia: dict[str, pin.Inertia]
                   ) -> pin.Inertia:
    """Set one fin's :func:`_numbers` and link inertias on ``model`` (its joints and frames at
    the ids of ``tree``): all but the inertia of the body the fin is mounted on, which gets the
    fin base's; return that share (in the frame of the joint the base is fixed to)."""
    joint, frame = tree.joints, tree.frames
    placements, frames, bounds = numbers
    model_placements = model.jointPlacements
    for name, placement in placements.items():
        model_placements[joint[name]] = placement
    model_frames = model.frames
    for name, placement in frames.items():
        model_frames[frame[name]].placement = placement
    lower, upper = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    nqs, idx_qs = model.nqs, model.idx_qs
    for name, (lo, hi) in bounds.items():
        j = joint[name]
        if nqs[j] == 0:
            continue  # a mimic joint: no coordinate of its own
        lower[idx_qs[j]], upper[idx_qs[j]] = lo, hi
    model.lowerPositionLimit, model.upperPositionLimit = lower, upper
    inertias = model.inertias
    base = None
    for link, name in LINK_JOINT.items():
        if name == "universe":
            mount = model_frames[frame["fin_mount"]]
            base = mount.placement.act(inertia[link])
            mount.inertia = inertia[link]
        else:
            inertias[joint[name]] = inertia[link]
    return base


def _checked_inertials(p: Mapping[str, float]) -> dict[str, Inertial]:
    """The LEFT fin's link inertials of design ``p``; degenerate ones raise."""
    inertials = link_inertials(dict(p))
    for link, i in inertials.items():
        # a NaN or an infinity anywhere makes the sum non-finite
        if not (i.mass > 0 and math.isfinite(i.com.sum() + i.inertia.sum())):
            raise FinValueError(f"the design parameters give link {link} no valid mass "
                                f"properties (mass {i.mass:g} kg): its parts are degenerate; "
                                f"check the part sizes")
    return inertials


def _fin_parts(p: Mapping[str, float], prefix: str, side: str, model: pin.Model,
               open_model: pin.Model, inertials: dict[str, Inertial]) -> FinModels:
    """The :class:`FinModels` of a fin ``prefix`` whose numbers are set on ``model`` and
    ``open_model`` (its loop, hull, clearance boxes and mimics from ``p``)."""
    s = 1.0 if side == "left" else -1.0
    ball = BallConstraint(
        body_a=prefix + "rear_link", p_ap=np.array([0.0, s * p["L5"], 0.0]),
        body_b=prefix + "connector", p_bq=np.array([-p["L2"], 0.0, 0.0]),
        frame_m=prefix + "ball_m", frame_n=prefix + "ball_n", max_tilt=float(p["ball_tilt_max"]),
        spin_joint=prefix + "dz_4_spin")
    hull = BodyHull(prefix + "fin_base",
                    np.array([-0.5 * p["l0"], -s * (p["body_clearance"] + p["body_half_width"]),
                              0.0]),
                    np.array([p["body_half_length"], p["body_half_width"],
                              p["body_half_height"]]))
    corners = {prefix + link: bounding_corners(shapes)
               for link, shapes in clearance_shapes(p, side).items()}
    mimics = {prefix + n: (prefix + "psi_1", 1.0, 0.0) for n in ("psi_2", "psi_3")}
    if not 0.0 < ball.max_tilt <= 0.5 * math.pi:
        raise FinValueError(f"ball_tilt_max = {ball.max_tilt} rad must lie in (0, pi/2]")
    return FinModels(model, open_model, ball, hull, corners, mimics, inertials)


def fin_models(params: Mapping[str, float], prefix: str = "", side: str = "left") -> FinModels:
    """The fin's models, loop, hull and clearance shapes for design ``params`` (every design
    parameter, SI, as :func:`~.parameters.resolve_parameters` gives them)."""
    if side not in ("left", "right"):
        raise FinValueError(f"side = {side!r} must be 'left' or 'right'")
    p = params
    s = 1.0 if side == "left" else -1.0
    inertials = _checked_inertials(p)
    inertia = {link: _inertia(i, s) for link, i in inertials.items()}
    template, open_template = _template(prefix, side)
    numbers = _numbers(p, s, template.model.frames[template.frames["fin_mount"]].placement)
    model, open_model = (_set_numbers(t, numbers, inertia) for t in (template, open_template))
    return _fin_parts(p, prefix, side, model, open_model, inertials)


# -- the manta robot: the hull and two fins (urdf/manta.urdf.xacro) ------------------------------

#: Each side's fin prefix in the manta robot.
ROBOT_PREFIXES = {"left": "left_", "right": "right_"}
#: The robot's models: the open tree with mimics, without, and without on a free-flyer root.
ROBOT_MODELS = ("model", "open_model", "floating_model")


class RobotModels(NamedTuple):
    """What :meth:`Robot.from_parameters <fin_kinematics.robot.Robot.from_parameters>` is built
    from (SI, base_link's frame).

    Attributes:
        model, open_model: the robot's tree with and without the mimic joints (base_link fixed);
        floating_model: ``open_model`` on a ``JointModelFreeFlyer`` root (``root_joint``);
        fins: {side: :class:`FinModels`} of each fin in ``model`` and ``open_model``.
    """

    model: pin.Model
    open_model: pin.Model
    floating_model: pin.Model
    fins: dict[str, FinModels]


@lru_cache(maxsize=1)
def _robot_template() -> dict[str, tuple[pin.Model, dict[str, _Tree]]]:
    """The trees of the packaged manta (``urdf/manta.urdf``), parsed once: for each of
    :data:`ROBOT_MODELS`, the model and each side's ids."""
    from ..paths import MANTA_URDF_PATH
    text = MANTA_URDF_PATH.read_text()
    out = {}
    for kind, model in zip(ROBOT_MODELS, (pin.buildModelFromXML(text, mimic=True),
                                          pin.buildModelFromXML(text),
                                          pin.buildModelFromXML(text, pin.JointModelFreeFlyer()))):
        out[kind] = (model, {side: _Tree(model, {n: model.getJointId(pre + n) for n in _JOINTS},
                                         {n: model.getFrameId(pre + n) for n in _FRAMES})
                             for side, pre in ROBOT_PREFIXES.items()})
    return out


def hull_inertia(p: Mapping[str, float]) -> pin.Inertia:
    """The hull's (``base_link``'s) mass properties: the solid box of ``body_half_*`` with
    ``body_mass`` about its centre (as ``urdf/manta.urdf.xacro`` writes them)."""
    m = p["body_mass"]
    x, y, z = (2.0 * p[f"body_half_{n}"] for n in ("length", "width", "height"))
    return pin.Inertia(m, np.zeros(3), np.diag([m * (y ** 2 + z ** 2) / 12,
                                                m * (x ** 2 + z ** 2) / 12,
                                                m * (x ** 2 + y ** 2) / 12]))


def robot_models(params: Mapping[str, float]) -> RobotModels:
    """The manta robot's models for design ``params`` (every design parameter, SI): the
    packaged manta's tree with both fins' numbers set (:func:`_numbers`, each fin mounted as
    the xacro mounts it: joint I at (l0 / 2, ±(body_half_width + body_clearance), 0)) and the
    hull's inertia on the body joint (the universe, or the free-flyer root)."""
    p = params
    inertials = _checked_inertials(p)
    hull = hull_inertia(p)
    sides = {}
    for side in ROBOT_PREFIXES:
        s = 1.0 if side == "left" else -1.0
        mount = pin.SE3(np.eye(3), np.array([0.5 * p["l0"],
                                             s * (p["body_half_width"] + p["body_clearance"]),
                                             0.0]))
        sides[side] = (_numbers(p, s, mount),
                       {link: _inertia(i, s) for link, i in inertials.items()})
    models = {}
    for kind, (template, trees) in _robot_template().items():
        model = template.copy()
        body = 1 if kind == "floating_model" else 0  # the joint base_link moves with
        total = hull
        for side, (numbers, inertia) in sides.items():
            total = total + _apply_numbers(model, trees[side], numbers, inertia)
        model.inertias[body] = total
        frame = model.frames[model.getFrameId("base_link")]
        if frame.inertia.mass > 0.0:  # the fixed trees carry the hull's inertia on its frame
            frame.inertia = hull
        models[kind] = model
    fins = {side: _fin_parts(p, ROBOT_PREFIXES[side], side, models["model"],
                             models["open_model"], inertials) for side in ROBOT_PREFIXES}
    return RobotModels(models["model"], models["open_model"], models["floating_model"], fins)
