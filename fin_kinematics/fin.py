"""The fin: its open tree in Pinocchio, the loop closure, the limits, and the inverse kinematics.

>>> import fin_kinematics as fk
>>> fin = fk.load()
>>> s = fin.inverse(alpha=0.5, beta=0.3)      # rad
>>> s.theta_1, s.theta_5, s.dz_4, s.tip
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin

from .ball_joint import tilt_from_axes, tilt_from_columns
from .closure import LoopClosure
from .body import BodyClearance
from .description.urdf import (build_model, check_urdf, read_ball_constraint, read_body_hull,
                               read_urdf)
from .errors import DescriptionError, FinValueError, LimitError
from .inverse import servo_angles
from .limits import LIMIT_NAMES, TOLERANCE, Limits, raise_if_violated
from .paths import URDF_DIR, URDF_PATH
from .state import FinState
from .threads import ThreadData
from .validation import degrees_hint, finite_number

#: Joints of the open tree, in the order of Fin.model's configuration q.
JOINTS = ("theta_1", "psi_1", "theta_2", "dz_3", "theta_5", "dz_4", "dz_4_spin")
FRAMES = ("fin_tip", "ball_m", "ball_n")
#: The type each of the fin's joints must have in its URDF (a continuous joint, for one, has two
#: configuration values and moves nothing the model expects).
JOINT_TYPES = {**dict.fromkeys(("theta_1", "theta_5", "theta_2", "psi_1", "psi_2", "psi_3",
                                "dz_4_spin"), "revolute"), "dz_3": "prismatic", "dz_4": "prismatic"}
#: The shortest l0 and L1 a fin may have [m] (the fin's: 172 and 104 mm).
MIN_LINK_LENGTH = 1e-3


class Fin:
    """One fin, built from URDF text.

    Args:
        urdf_xml: the fin's URDF (``urdf/fin.urdf`` or a variant rendered from the xacro).
        prefix: the prefix of the fin's joint and frame names (xacro arg ``prefix``).
        urdf_path: where the URDF came from, for meshes and messages.

    Attributes:
        model: the open tree in Pinocchio with the compliant coupling honoured
            (``mimic=True``: psi_2 = psi_3 = psi_1, Psi = 3 psi_1); open_model: the same tree
            without the coupling (each psi_i its own joint), for the loop and the dynamics.
        params, side: the design parameters and side of a fin built from them
            (:meth:`from_parameters`), else None; key: what identifies the fin's description
            (its URDF text, or its parameters), for caches.
        closure: the ball joint m = n as a Pinocchio constraint, with its Newton solver.
        limits: servo ranges, Psi, dz_3, dz_4, the ball tilt and the body clearance, from the
            URDF.
        body: the clearance to the robot's body hull (``<fin:body_hull>``), or None.
        l0, L1: joint V's distance behind joint I and the lateral link's length [m], read from
            the model (used by the inverse kinematics, eqs. 22-25).
    """

    def __init__(self, urdf_xml: str, *, prefix: str = "", urdf_path: Path | None = None):
        self._urdf_xml = urdf_xml
        self.urdf_path = urdf_path
        self.prefix = prefix
        self.params = None
        self.side = None
        self.key = urdf_xml
        source = f"URDF {str(urdf_path)!r}" if urdf_path is not None else "the URDF text"
        self._source = source
        root = check_urdf(urdf_xml, source)
        kinds = {j.attrib.get("name"): j.attrib.get("type") for j in root.findall("joint")}
        for n, kind in JOINT_TYPES.items():
            if kinds.get(prefix + n, kind) != kind:
                raise DescriptionError(f"{source}: joint {prefix + n!r} is type="
                                       f"{kinds[prefix + n]!r}: the fin's {n} must be a {kind} "
                                       f"joint")
        self.model = build_model(urdf_xml, source, mimic=True)
        try:
            self.ball = read_ball_constraint(urdf_xml, prefix)
        except DescriptionError as e:
            raise DescriptionError(f"{source}: {e}") from None
        self.open_model = build_model(urdf_xml, source)
        hull = read_body_hull(urdf_xml, prefix)
        self._data = ThreadData(self.model)  # shared with the body clearance
        self._setup(None if hull is None else BodyClearance(self.model, urdf_xml, hull, prefix,
                                                            data=self._data))

    @classmethod
    def from_parameters(cls, params: dict[str, float] | None = None, *, prefix: str = "",
                        side: str = "left") -> "Fin":
        """The fin of design ``params`` (names of ``urdf/fin_parameters.xacro`` without
        ``fin_``, SI; unknown names and values outside their ranges raise
        :class:`FinValueError`), built straight from them: the xacro's tree with the numbers
        set (:mod:`fin_kinematics.description.model`), no xacro rendered and no URDF written.
        Its :attr:`urdf_xml` is rendered from the xacro when first read."""
        from .description.model import fin_models
        from .description.parameters import resolve_parameters
        p = resolve_parameters(params)
        return cls._from_models(fin_models(p, prefix, side), p, prefix, side, "parameters")

    @classmethod
    def _from_models(cls, parts, p: dict[str, float], prefix: str, side: str,
                     kind: str) -> "Fin":
        """The fin of :class:`~.description.model.FinModels` ``parts`` built from design ``p``
        (``kind``: what the models are, for :attr:`key`: "parameters" for the fin alone)."""
        self = cls.__new__(cls)
        self._urdf_xml = None
        self.urdf_path = None
        self.prefix = prefix
        self.params = p
        self.side = side
        self.key = (kind, prefix, side, tuple(sorted(p.items())))
        self._source = "the fin's parameters"
        self.model, self.open_model, self.ball = parts.model, parts.open_model, parts.ball
        self._data = ThreadData(self.model)  # shared with the body clearance
        # the xacro's tree, whose planar clearance and closed-form start hold for every
        # variant (tests/test_variant.py): each checked at one (theta_1, Psi) pair, all 33
        # points, and at three servo pairs (Delta < 0, = 0, > 0), against Pinocchio
        self._setup(BodyClearance(self.model, None, parts.hull, prefix, corners=parts.corners,
                                  open_model=self.open_model, mimics=parts.mimics, checks=1,
                                  data=self._data),
                    checks=2)
        return self

    @property
    def urdf_xml(self) -> str:
        """The fin's URDF text (a fin built from parameters: the xacro rendered with them and
        their inertials, when first read)."""
        if self._urdf_xml is None:
            if self.key[0] != "parameters":
                raise FinValueError(f"fin {self.prefix!r} of a robot built from its parameters "
                                    f"has no URDF text (urdf/manta.urdf.xacro takes no design "
                                    f"args)")
            from .description.generate import render_variant
            self._urdf_xml = render_variant(self.params, {"prefix": self.prefix,
                                                          "side": self.side})
        return self._urdf_xml

    def _setup(self, body: BodyClearance | None, checks: int = 15) -> None:
        """Everything built from :attr:`model` (its per-thread data ``_data`` made),
        :attr:`open_model`, :attr:`ball` and the body clearance (``checks``: of the loop's
        closed form, see :class:`LoopClosure`)."""
        prefix = self.prefix
        self.closure = LoopClosure(self.open_model, self.ball, prefix, checks=checks)
        self.limits = Limits.from_model(self.model, self.ball.max_tilt, prefix)
        self.body = body
        m = self.model
        for n in JOINTS:
            if not m.existJointName(prefix + n):
                raise DescriptionError(f"the fin URDF has no joint {prefix + n!r}")
        self._iq = {n: m.idx_qs[m.getJointId(prefix + n)] for n in JOINTS}
        self._frame = {}
        for n in FRAMES:
            if not m.existFrame(prefix + n):
                raise DescriptionError(f"the fin URDF has no frame {prefix + n!r}")
            self._frame[n] = m.getFrameId(prefix + n)
        j1, j5, j2 = (m.getJointId(prefix + n) for n in ("theta_1", "theta_5", "theta_2"))
        self.l0 = float(np.linalg.norm(m.jointPlacements[j5].translation
                                       - m.jointPlacements[j1].translation))
        self.L1 = float(np.linalg.norm(m.jointPlacements[j2].translation))
        for name, length, what, why in (
                ("l0", self.l0, f"joint {prefix + 'theta_5'!r} behind {prefix + 'theta_1'!r}",
                 "with l0 = 0 the fin cannot pitch (eq. 22: theta_5 - theta_1 = "
                 "atan(l0 tan beta / L1))"),
                ("L1", self.L1, f"joint {prefix + 'theta_2'!r} from {prefix + 'theta_1'!r}, "
                 f"the lateral link", "the inverse kinematics divide by it (eqs. 22-25)")):
            if not length >= MIN_LINK_LENGTH:
                raise DescriptionError(f"{self._source}: {name} = {length * 1e3:.3g} mm ({what}) must be "
                                       f">= {MIN_LINK_LENGTH * 1e3:g} mm: {why}")
        self._spin_iv = self.closure._iv_spin
        self._valid = {n: f"[{self.limits[n].lower:.4g}, {self.limits[n].upper:.4g}] rad "
                          f"([{math.degrees(self.limits[n].lower):.4g}, "
                          f"{math.degrees(self.limits[n].upper):.4g}] deg)"
                       for n in ("theta_1", "theta_5", "psi")}
        # (lower, upper, upper_only) per limit, in report order, for the check inside solve
        self._bounds = tuple((lim.lower, lim.upper, lim.upper_only) for lim in self.limits)
        # the check inside solve knows these six values and the body clearance; another set of
        # limits is checked through the state's LimitCheck objects
        self._six_limits = tuple(lim.name for lim in self.limits) == LIMIT_NAMES
        # q is linear in (theta_1, theta_5, psi, theta_2, dz_3, dz_4, spin)
        zero = self.configuration()
        self._q_zero = zero
        self._q_map = np.array([self.configuration(**{n: 1.0}) - zero for n in (
            "theta_1", "theta_5", "psi", "theta_2", "dz_3", "dz_4", "spin")])

    @property
    def data(self) -> pin.Data:
        """The calling thread's Pinocchio data of :attr:`model` (one per thread)."""
        return self._data.get()

    def __reduce__(self):
        """Pickled as its URDF text, prefix and source path: the other side builds the same
        fin (the same model, so the same results bit for bit); per-thread data is not sent. A fin
        built from its parameters is pickled as them and built from them again."""
        if self.params is not None and self.key[0] == "robot parameters":
            from .robot import _rebuild_robot_fin
            return _rebuild_robot_fin, (dict(self.params), self.side)
        if self.params is not None:
            return _rebuild_fin_from_parameters, (dict(self.params), self.prefix, self.side)
        return _rebuild_fin, (self.urdf_xml, self.prefix, self.urdf_path)

    # -- loading ---------------------------------------------------------------------------------
    @classmethod
    def from_urdf(cls, path: str | Path, prefix: str = "") -> "Fin":
        path = Path(path)
        return cls(read_urdf(path), prefix=prefix, urdf_path=path.resolve())

    def geometry_model(self, kind: str = "visual") -> pin.GeometryModel:
        """Pinocchio's visual or collision geometry, meshes resolved next to the URDF.

        The URDF's mesh paths are relative (``../meshes/left/*.stl``): Pinocchio resolves them
        against ``package_dirs``, here the URDF's own folder. No ROS package path is needed.
        """
        types = {"visual": pin.GeometryType.VISUAL, "collision": pin.GeometryType.COLLISION}
        if kind not in types:
            raise FinValueError(f"kind = {kind!r} must be 'visual' or 'collision'")
        folder = self.urdf_path.parent if self.urdf_path is not None else URDF_DIR
        try:
            return pin.buildGeomFromUrdfString(self.model, self.urdf_xml, types[kind],
                                               package_dirs=[str(folder)])
        except ValueError as e:  # Pinocchio: "Mesh ../meshes/left/x.stl could not be found."
            source = f"URDF {str(self.urdf_path)!r}" if self.urdf_path is not None else \
                "the URDF"
            raise DescriptionError(
                f"{source}: {str(e).strip().rstrip('.')} (relative to {str(folder)!r}): keep "
                f"its meshes folder beside it (`fin-kinematics urdf` writes both)") from None

    # -- configurations ----------------------------------------------------------------------------
    def configuration(self, theta_1: float = 0.0, theta_5: float = 0.0, psi: float = 0.0,
                      theta_2: float = 0.0, dz_3: float = 0.0, dz_4: float = 0.0,
                      spin: float = 0.0) -> np.ndarray:
        """The open tree's q (any values, the loop need not be closed). SI units."""
        q = pin.neutral(self.model)
        for n, v in (("theta_1", theta_1), ("theta_5", theta_5), ("psi_1", psi / 3.0),
                     ("theta_2", theta_2), ("dz_3", dz_3), ("dz_4", dz_4), ("dz_4_spin", spin)):
            q[self._iq[n]] = v
        return q

    def frame_placement(self, q: np.ndarray, frame: str = "fin_tip") -> pin.SE3:
        """World placement of ``frame`` (a URDF link or joint name, prefix optional) at ``q``."""
        if not isinstance(frame, str):
            raise FinValueError(f"frame must be a frame name (str), got {type(frame).__name__}")
        name = frame if self.model.existFrame(frame) else self.prefix + frame
        if not self.model.existFrame(name):
            names = sorted({f.name for f in self.model.frames} - {"universe"})
            raise FinValueError(f"no frame {frame!r} in the fin model; valid frames: "
                                f"{', '.join(names)}")
        q = np.asarray(q, dtype=float)
        if q.shape != (self.model.nq,):
            raise FinValueError(f"q must have shape ({self.model.nq},), got {q.shape}")
        pin.forwardKinematics(self.model, self.data, q)
        return pin.updateFramePlacement(self.model, self.data, self.model.getFrameId(name)).copy()

    def frame_position(self, q: np.ndarray, frame: str = "fin_tip") -> np.ndarray:
        """World position of ``frame`` at ``q`` [m]."""
        return self.frame_placement(q, frame).translation.copy()

    def configurations(self, theta_1, theta_5, psi, theta_2, dz_3, dz_4, spin) -> np.ndarray:
        """:meth:`configuration` for arrays of joint values (broadcast): shape (N, nq)."""
        v = np.stack(np.broadcast_arrays(*(np.asarray(a, dtype=float).ravel() for a in (
            theta_1, theta_5, psi, theta_2, dz_3, dz_4, spin))), 1)
        return self._q_zero + v @ self._q_map

    def tips(self, q: np.ndarray) -> np.ndarray:
        """Fin tip T_f [m] for each row of ``q`` (N, nq): shape (N, 3)."""
        model, data, fid = self.model, self.data, self._frame["fin_tip"]
        fk, place = pin.forwardKinematics, pin.updateFramePlacement
        out = np.empty((len(q), 3))
        for i, qi in enumerate(q):
            fk(model, data, qi)
            out[i] = place(model, data, fid).translation
        return out

    # -- the closed loop -------------------------------------------------------------------------
    def solve(self, theta_1: float, theta_5: float, psi: float = 0.0, *,
              warm: FinState | None = None, guess: tuple[float, float, float] | None = None,
              check_limits: bool = True) -> FinState:
        """Close the loop for servo angles ``theta_1``, ``theta_5`` and bend ``psi`` [rad].

        ``warm``: a nearby solved state, Newton's start where the fin's geometry has no closed
        form (with one, the closed form is the better start); ``guess``: (theta_2 [rad],
        dz_3 [m], dz_4 [m]) to start Newton from. Neither can change the result: a start that
        fails or lands off the assembly branch falls back to the cold solve. Raises
        :class:`LimitError` when a limit is broken (``check_limits=False`` returns the flagged
        state instead), :class:`ClosureError` when Newton does not converge, and
        :class:`FinValueError` for NaN, infinite or non-numeric input (also in ``warm`` or
        ``guess``) or ``|theta_5 - theta_1| >= 90 deg``, where the loop cannot close.
        """
        if not (type(theta_1) is float and type(theta_5) is float and type(psi) is float
                and math.isfinite(theta_1 + theta_5 + psi)):
            theta_1 = finite_number("theta_1", theta_1, "rad", self._valid["theta_1"])
            theta_5 = finite_number("theta_5", theta_5, "rad", self._valid["theta_5"])
            psi = finite_number("psi", psi, "rad", self._valid["psi"])
        delta = theta_5 - theta_1
        if not abs(delta) < 0.5 * math.pi:
            raise FinValueError(
                f"theta_5 - theta_1 = {delta:.6g} rad ({math.degrees(delta):.3f} deg) must lie in "
                f"(-90, 90) deg: the rear link cannot reach the connector beyond"
                + self._degrees_hint(theta_1=theta_1, theta_5=theta_5, psi=psi))
        lc = self.closure
        start = None
        if warm is not None:
            if not isinstance(warm, FinState):
                raise FinValueError(f"warm must be a FinState (a solved state of this fin); got "
                                    f"{type(warm).__name__}: {warm!r}")
            if lc.predictor is None:
                start = (warm.theta_2, warm.dz_3, warm.dz_4)
        sol = lc.solve(theta_1, theta_5, guess, warm=start)
        return self._state(theta_1, theta_5, psi, sol, check_limits)

    def _state(self, theta_1: float, theta_5: float, psi: float, sol, check_limits: bool
               ) -> FinState:
        """The state of a closed loop ``sol`` (the closure's data of this thread holds it, with
        the spin at 0): ball tilt, limits checked; q, tip and the limit objects when read."""
        lc = self.closure
        data, cdata, _ = lc._work()
        s_m = lc.spin_axis_m
        if s_m is not None:
            # in frame ball_m: the rest direction is its z axis, the spin axis is fixed
            (_, _, ux), (_, _, uy), (_, _, uz) = cdata.c1Mc2.rotation.tolist()
            tilt, spin, locked = tilt_from_axes(ux, uy, uz, 0.0, 0.0, 1.0, s_m)
        else:
            spin_iv = self._spin_iv
            tilt, spin, locked = tilt_from_columns(
                cdata.oMc2.rotation.tolist(), cdata.oMc1.rotation.tolist(),
                data.J[3:6, spin_iv].tolist() if spin_iv is not None else None)
        state = FinState(theta_1, theta_5, psi, sol[0], sol[1], sol[2], spin, None, None,
                         sol[3], sol[4], tilt, locked, None, fin=self)
        if check_limits:
            ok = self._six_limits
            if ok:
                for v, (lo, hi, upper_only) in zip((theta_1, theta_5, psi, sol[1], sol[2], tilt),
                                                   self._bounds):
                    if not (hi - v >= -TOLERANCE and (upper_only or v - lo >= -TOLERANCE)):
                        ok = False
                        break
                else:
                    body = self.body
                    ok = body is None or body.clear(theta_1, psi, TOLERANCE)
            if not ok:
                try:
                    raise_if_violated(state.limits, state)
                except LimitError as e:
                    hint = self._degrees_hint(theta_1=theta_1, theta_5=theta_5, psi=psi)
                    if hint:
                        e.args = (str(e) + hint,)
                    raise
        return state

    def body_clearance(self, theta_1: float, psi: float) -> float:
        """The clearance [m] of the fin's lateral link and PETG segments to the body hull at
        ``theta_1`` and bend ``psi`` [rad] (negative: inside; infinite without a
        ``<fin:body_hull>``)."""
        return math.inf if self.body is None else self.body.clearance(theta_1, psi)

    def body_clearances(self, theta_1, psi) -> np.ndarray:
        """:meth:`body_clearance` for arrays (broadcast) [m]."""
        if self.body is None:
            return np.full(np.broadcast(np.asarray(theta_1), np.asarray(psi)).shape, math.inf)
        return self.body.clearance_batch(theta_1, psi)

    def _degrees_hint(self, **angles: float) -> str:
        """A hint for inputs [rad] outside their servo or bend range that look like degrees."""
        for name, v in angles.items():
            lim = self.limits[name]
            hint = degrees_hint(v, lim.lower, lim.upper)
            if hint:
                return hint.replace("angles are in rad", f"{name} is in rad", 1)
        return ""

    def inverse(self, alpha: float, beta: float, k: float = 1.0, *,
                warm: FinState | None = None, guess: tuple[float, float, float] | None = None,
                check_limits: bool = True) -> FinState:
        """The fin for flap ``alpha`` and pitch ``beta`` [rad]; ``k`` is the flap's share on the
        spatial mechanism (eq. 27; ``k = 1``: the 2-DoF fin, Psi = 0). See :meth:`solve`."""
        t = servo_angles(alpha, beta, k, self.l0, self.L1)
        return self.solve(t.theta_1, t.theta_5, t.psi, warm=warm, guess=guess,
                          check_limits=check_limits)


def _rebuild_fin(urdf_xml: str, prefix: str, urdf_path: Path | None) -> Fin:
    """A :class:`Fin` from its pickle (:meth:`Fin.__reduce__`)."""
    return Fin(urdf_xml, prefix=prefix, urdf_path=urdf_path)


def _rebuild_fin_from_parameters(params: dict, prefix: str, side: str) -> "Fin":
    """A :class:`Fin` built from parameters, from its pickle (:meth:`Fin.__reduce__`)."""
    return Fin.from_parameters(params, prefix=prefix, side=side)


def load(urdf: str | Path | None = None, *, prefix: str = "", **xacro_args: object) -> Fin:
    """The packaged default fin; or the fin of a URDF file; or a variant of the xacro.

    >>> load()                       # urdf/fin.urdf
    >>> load("my_fin.urdf")          # any fin URDF
    >>> load(L1=0.12, l0=0.15)       # urdf/fin.urdf.xacro with these args (SI units)
    """
    if urdf is not None:
        if xacro_args:
            raise FinValueError("give either a URDF path or xacro args, not both")
        return Fin.from_urdf(urdf, prefix=prefix)
    if not xacro_args and not prefix:
        return Fin.from_urdf(URDF_PATH)
    from .description.parameters import default_parameters, resolve_parameters
    from .description.xacro import render
    # design parameters among the args: numbers, finite, > 0 where they must be (a length <= 0
    # raises FinValueError naming it instead of building a fin that cannot close)
    known = default_parameters()
    resolve_parameters({n: v for n, v in xacro_args.items() if n in known})
    if prefix:
        xacro_args["prefix"] = prefix
    return Fin(render(xacro_args), prefix=prefix)
