"""Property: every call returns a closed configuration or raises a FinError, never a silent
wrong state."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st

import fin_kinematics as fk

FIN = fk.load()
angles = st.one_of(st.floats(min_value=-3.5, max_value=3.5),
                   st.sampled_from([math.nan, math.inf, -math.inf, 1e300, -0.0]))


def _closed(s: fk.FinState, check_limits: bool) -> None:
    assert s.residual <= 1e-10
    gap = FIN.frame_position(s.q, "ball_n") - FIN.frame_position(s.q, "ball_m")
    assert math.sqrt(sum(g * g for g in gap)) <= 1e-10
    if check_limits:
        assert s.feasible


@settings(max_examples=400, deadline=None)
@given(angles, angles, angles, st.booleans())
def test_solve_closes_or_raises(theta_1, theta_5, psi, check_limits):
    try:
        s = FIN.solve(theta_1, theta_5, psi, check_limits=check_limits)
    except fk.FinError:
        return
    _closed(s, check_limits)


@settings(max_examples=400, deadline=None)
@given(angles, angles, st.one_of(st.floats(-0.5, 1.5), st.just(math.nan)), st.booleans())
def test_inverse_closes_or_raises(alpha, beta, k, check_limits):
    try:
        s = FIN.inverse(alpha, beta, k, check_limits=check_limits)
    except fk.FinError:
        return
    _closed(s, check_limits)
    split_ok = abs(s.alpha_1 - k * alpha) <= 1e-9 * max(1.0, abs(alpha))
    assert split_ok
