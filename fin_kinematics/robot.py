"""The manta robot: a body hull and two mirrored fins (``urdf/manta.urdf``), and their swimming.

Units SI (m, rad, s); positions in the robot's base frame (base_link at the hull's centre, x
forward, y toward the left fin, z up). Each fin is a :class:`~fin_kinematics.Fin` of the whole
robot's URDF with its own prefix (``left_``, ``right_``): its joints, its loop closure and its
limits are its own, and its configurations are of the whole robot's model with the other fin at
rest.

>>> import fin_kinematics as fk
>>> robot = fk.load_robot()
>>> robot.left.solve(0.2, 0.5).tip, robot.right.solve(0.2, 0.5).tip   # mirrored through y = 0
>>> swim = robot.swim(fk.cpg(), k=0.4)                                # straight: both alike
>>> turn = robot.swim(fk.cpg(), k=0.4, amplitude=(1.0, 0.5))          # the right fin flaps less
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pinocchio as pin

from .description.urdf import read_urdf
from .errors import FinValueError
from .fin import Fin
from .inputs import Motion
from .paths import MANTA_URDF_PATH
from .state import FinState
from .trajectory import Trajectory, solve_trajectory
from .validation import finite_number

SIDES = ("left", "right")


@dataclass(frozen=True)
class RobotState:
    """Both fins solved: each fin's state, and ``q``, the robot model's configuration."""

    left: FinState
    right: FinState
    q: np.ndarray


@dataclass(frozen=True)
class RobotTrajectory:
    """Both fins over one motion: each fin's trajectory (same times ``t`` [s]) and ``q`` (N, nq),
    the robot model's configurations. ``phase`` [rad]: how far the right fin lags the left;
    ``amplitude``: the (left, right) scale of flap and pitch."""

    left: Trajectory
    right: Trajectory
    q: np.ndarray
    phase: float
    amplitude: tuple[float, float]

    @property
    def t(self) -> np.ndarray:
        return self.left.t

    def __len__(self) -> int:
        return len(self.left)

    def as_trajectory(self, name: str = "manta") -> Trajectory:
        """The left fin's trajectory carrying the robot's configurations ``q`` (both fins move
        when it is drawn with the robot's model; its ``tip`` is the left fin's)."""
        return replace(self.left, q=self.q, name=name)


class Robot:
    """The manta robot of a URDF with two fins (default ``urdf/manta.urdf``).

    Attributes:
        left, right: the fins (prefixes ``left_``, ``right_``), each a :class:`Fin`.
        model: the robot's Pinocchio model (the left fin's; both fins share its joint order).
    """

    def __init__(self, urdf_xml: str, *, urdf_path: Path | None = None,
                 prefixes: tuple[str, str] = ("left_", "right_")):
        self._urdf_xml = urdf_xml
        self.urdf_path = urdf_path
        self.params = None
        self.left = Fin(urdf_xml, prefix=prefixes[0], urdf_path=urdf_path)
        self.right = Fin(urdf_xml, prefix=prefixes[1], urdf_path=urdf_path)
        self.model = self.left.model
        self._neutral = self.left.configuration()
        self._swimming = None

    @classmethod
    def from_parameters(cls, params: dict[str, float] | None = None) -> "Robot":
        """The manta of design ``params`` (names of ``urdf/fin_parameters.xacro`` without
        ``fin_``, SI; both fins and the hull), built straight from them: the packaged manta's
        tree with the numbers set (:func:`~.description.model.robot_models`), no xacro rendered.
        ``tests/test_robot.py`` holds it equal to ``urdf/manta.urdf`` at the defaults and to the
        manta xacro rendered with other parameters."""
        from .description.model import ROBOT_PREFIXES, robot_models
        from .description.parameters import resolve_parameters
        p = resolve_parameters(params)
        parts = robot_models(p)
        self = cls.__new__(cls)
        self._urdf_xml = None
        self.urdf_path = None
        self.params = p
        self.left, self.right = (Fin._from_models(parts.fins[side], p, ROBOT_PREFIXES[side],
                                                  side, "robot parameters") for side in SIDES)
        self.model = self.left.model
        self._neutral = self.left.configuration()
        self._swimming = swimming_models(parts.open_model, parts.floating_model,
                                         self._spins())
        return self

    def __reduce__(self):
        """Pickled as its URDF text (or its parameters) and built again on the other side."""
        if self.params is not None:
            return Robot.from_parameters, (dict(self.params),)
        return _rebuild_robot, (self._urdf_xml, self.urdf_path,
                                (self.left.prefix, self.right.prefix))

    @property
    def urdf_xml(self) -> str:
        """The robot's URDF text (a robot built from its parameters has none: the manta xacro
        takes no design args)."""
        if self._urdf_xml is None:
            raise FinValueError("a robot built from its parameters has no URDF text "
                                "(urdf/manta.urdf.xacro takes no design args)")
        return self._urdf_xml

    @property
    def fins(self) -> dict[str, Fin]:
        return {"left": self.left, "right": self.right}

    def _spins(self) -> list[str]:
        return [f.ball.spin_joint for f in (self.left, self.right) if f.ball.spin_joint]

    def swimming_models(self) -> tuple[pin.Model, pin.Model]:
        """(fixed-base, free-flyer) models for swimming: the open tree (no mimic joints) with
        the rear links' spins locked at 0, gravity off (see :func:`swimming_models`)."""
        if self._swimming is None:
            text = self.urdf_xml
            self._swimming = swimming_models(pin.buildModelFromXML(text),
                                             pin.buildModelFromXML(text,
                                                                   pin.JointModelFreeFlyer()),
                                             self._spins())
        return self._swimming

    def configuration(self, left_q: np.ndarray, right_q: np.ndarray) -> np.ndarray:
        """The robot's q from each fin's q (each with the other fin at rest)."""
        return np.asarray(left_q) + np.asarray(right_q) - self._neutral

    def solve(self, left: tuple[float, ...], right: tuple[float, ...] | None = None,
              **kwargs) -> RobotState:
        """Close both loops: ``left`` and ``right`` are (theta_1, theta_5[, psi]) [rad] (right
        defaults to left's); keyword arguments go to :meth:`Fin.solve`."""
        sl = self.left.solve(*left, **kwargs)
        sr = self.right.solve(*(left if right is None else right), **kwargs)
        return RobotState(sl, sr, self.configuration(sl.q, sr.q))

    def swim(self, motion: Motion, k: float = 1.0, *, phase: float = 0.0,
             amplitude: tuple[float, float] = (1.0, 1.0), check_limits: bool = False
             ) -> RobotTrajectory:
        """Both fins on ``motion`` with flap share ``k``: the right fin lags by ``phase`` [rad of
        the flapping cycle; needs a periodic motion] and each side's flap and pitch are scaled
        by ``amplitude`` = (left, right). Straight swimming: phase 0, equal amplitudes; turning:
        a smaller amplitude on the inner side. Limits are flagged per sample
        (``check_limits=True`` raises instead)."""
        phase = finite_number("phase", phase, "rad")
        if len(amplitude) != 2:
            raise FinValueError(f"amplitude = {amplitude!r} must be (left, right)")
        scales = tuple(finite_number(f"amplitude[{side}]", a, "", "[0, 1]")
                       for side, a in zip(SIDES, amplitude))
        for side, a in zip(SIDES, scales):
            if not 0.0 <= a <= 1.0:
                raise FinValueError(f"amplitude {side} = {a:g} must lie in [0, 1]")
        right_motion = motion
        if phase != 0.0:
            if motion.period is None:
                raise FinValueError(f"phase = {phase:g} rad needs a periodic motion "
                                    f"({motion.name!r} has no period)")
            shift = phase / (2.0 * math.pi) * motion.period
            right_motion = replace(
                motion, alpha=np.interp(motion.t - shift, motion.t, motion.alpha,
                                        period=motion.period),
                beta=np.interp(motion.t - shift, motion.t, motion.beta, period=motion.period),
                name=f"{motion.name} (lag {math.degrees(phase):g} deg)")
        left = solve_trajectory(self.left, motion.scaled(scales[0], scales[0]), k,
                                check_limits=check_limits)
        right = solve_trajectory(self.right, right_motion.scaled(scales[1], scales[1]), k,
                                 check_limits=check_limits)
        q = left.q + right.q - self._neutral
        return RobotTrajectory(left, right, q, phase, scales)


def swimming_models(fixed: pin.Model, floating: pin.Model, spins: list[str]
                    ) -> tuple[pin.Model, pin.Model]:
    """(the fixed-base model, the free-flyer model) of a robot's open tree (no mimic joints),
    fixed and on a free-flyer root, with the ``spins`` joints locked at 0 and no gravity; the
    free-flyer's joints after the root are the fixed one's."""
    models = []
    for full in (fixed, floating):
        lock = [full.getJointId(n) for n in spins if full.existJointName(n)]
        m = pin.buildReducedModel(full, lock, pin.neutral(full)) if lock else full.copy()
        m.gravity.linear = np.zeros(3)
        models.append(m)
    fixed, free = models
    if list(fixed.names)[1:] != list(free.names)[2:]:
        raise FinValueError("the fixed and floating models' joints differ")  # pragma: no cover
    return fixed, free


def _rebuild_robot(urdf_xml: str, urdf_path: Path | None, prefixes: tuple[str, str]) -> "Robot":
    """A :class:`Robot` from its pickle (:meth:`Robot.__reduce__`)."""
    return Robot(urdf_xml, urdf_path=urdf_path, prefixes=prefixes)


def _rebuild_robot_fin(params: dict, side: str) -> Fin:
    """A fin of a robot built from parameters, from its pickle (:meth:`Fin.__reduce__`)."""
    return Robot.from_parameters(params).fins[side]


def load_robot(urdf: str | Path | None = None) -> Robot:
    """The packaged manta robot (``urdf/manta.urdf``), or a robot URDF with fins ``left_`` and
    ``right_``."""
    path = Path(urdf) if urdf is not None else MANTA_URDF_PATH
    return Robot(read_urdf(path), urdf_path=path.resolve())
