"""Searches over an input's amplitude, each by solving whole trajectories (SI units).

- :func:`match_tip_swing`: the flap scale that gives a fin the tip flap-angle range of another
  run, for like-for-like comparisons of the 2-DoF and 3-DoF fins (SPEC §4).
- :func:`beta_max_reach`: the largest CPG pitch amplitude beta_max inside every limit, and the
  limit that stops it (the paper's open question of §5: does the ball joint's ±14° cap beta_max?).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import FinError, FinValueError
from .fin import Fin
from .inputs import Motion, cpg
from .limits import TOLERANCE
from .study import Study, measure
from .trajectory import solve_trajectory
from .validation import finite_number


def match_tip_swing(fin: Fin, motion: Motion, k: float, target: float, *,
                    tol: float = 1e-5, max_iterations: int = 20) -> tuple[float, Study]:
    """The scale s of ``motion``'s flap alpha (beta unchanged) for which the fin with flap share
    ``k`` sweeps the tip through a flap-angle range of ``target`` [rad], to ``tol`` [rad], by the
    secant method. Returns (s, the study of that run); the run's limits are flagged, not
    enforced (see :attr:`Study.first_violation`)."""
    target = finite_number("target", target, "rad")
    if not 0 < target < math.pi:
        raise FinValueError(f"target = {target} rad is the tip's flap-angle range: it must lie in "
                            f"(0, pi)")

    def swing(s: float) -> tuple[float, Study]:
        st = measure(solve_trajectory(fin, motion.scaled(alpha=s), k, check_limits=False))
        return st.tip.flap_angle.width - target, st

    s0, (g0, st0) = 1.0, swing(1.0)
    if abs(g0) <= tol:
        return s0, st0
    s1 = target / (g0 + target)                  # the swing is nearly proportional to s
    g1, st1 = swing(s1)
    for _ in range(max_iterations):
        if abs(g1) <= tol:
            return s1, st1
        if g1 == g0:
            break
        s2 = s1 - g1 * (s1 - s0) / (g1 - g0)
        if not s2 > 0:
            break
        s0, g0 = s1, g1
        s1 = s2
        g1, st1 = swing(s1)
    raise FinValueError(f"no flap scale gives a tip swing of {math.degrees(target):.3f} deg with "
                        f"k = {k:g} (last scale {s1:.4g}, swing off by "
                        f"{math.degrees(g1):.3g} deg)")


@dataclass(frozen=True)
class BetaReach:
    """The largest CPG beta_max [rad] inside every limit, and what stops it.

    Attributes:
        beta_max: the reach, to ``tol``; just_beyond: the beta_max past it that was tried.
        binding: the limits broken just beyond the reach (the first to bind).
        ball_tilt: the ball joint's largest tilt at the reach [rad], against ``ball_tilt_limit``.
        alpha_max, f, k: the rest of the CPG input.
    """

    beta_max: float
    just_beyond: float
    binding: tuple[str, ...]
    ball_tilt: float
    ball_tilt_limit: float
    alpha_max: float
    f: float
    k: float

    def to_dict(self) -> dict:
        d = 180.0 / math.pi
        return {"beta_max_deg": self.beta_max * d, "just_beyond_deg": self.just_beyond * d,
                "binding": list(self.binding), "ball_tilt_deg": self.ball_tilt * d,
                "ball_tilt_limit_deg": self.ball_tilt_limit * d,
                "alpha_max_deg": self.alpha_max * d, "f_hz": self.f, "k": self.k}


def beta_max_reach(fin: Fin, *, alpha_max: float = math.radians(60), f: float = 0.15,
                   k: float = 1.0, duration: float = 6.6, rate: float = 100.0,
                   tol: float = math.radians(0.01)) -> BetaReach:
    """Bisect the CPG's beta_max (eqs. 19-20) over (0, 90) deg for the largest value at which
    every sample keeps every limit; the other inputs as given (defaults: §3)."""

    def broken(beta_max: float) -> tuple[tuple[str, ...], float]:
        try:
            tr = solve_trajectory(fin, cpg(f, alpha_max, beta_max, duration, rate), k,
                                  check_limits=False)
        except FinError:                 # the loop cannot close (|theta_5 - theta_1| >= 90 deg)
            return ("closure",), math.nan
        names = tuple(n for n, m in tr.margins.items() if m.min() < -TOLERANCE)
        return names, float(tr.ball_tilt.max())

    lo, hi = 0.0, math.radians(89.0)
    names, tilt_lo = broken(lo)
    if names:
        raise FinValueError(f"the CPG with alpha_max = {math.degrees(alpha_max):g} deg, f = {f:g} "
                            f"Hz, k = {k:g} breaks {', '.join(names)} even at beta_max = 0")
    hi_names, _ = broken(hi)
    if not hi_names:
        return BetaReach(hi, hi, (), broken(hi)[1], fin.limits["ball_tilt"].upper, alpha_max, f, k)
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        names, tilt = broken(mid)
        if names:
            hi, hi_names = mid, names
        else:
            lo, tilt_lo = mid, tilt
    return BetaReach(lo, hi, hi_names, tilt_lo, fin.limits["ball_tilt"].upper, alpha_max, f, k)
