"""The swimming claims (2-DoF against 3-DoF): the rule on hand-made numbers, the secant match,
and ``fin-kinematics swim --claims`` on a short, coarse configuration (normal-force water,
20 Hz, one period; the rises from rest a few hundred seconds): what it checks (the files, the
matches, the verdicts' rule) holds at any step."""

import json
import math
import subprocess
import sys

import pytest

from fin_kinematics.errors import FinValueError, LimitError
from fin_kinematics.swim import claims as sc
from fin_kinematics.verdicts import FAILS, HOLDS, PARTLY

SHORT = ["--claims", "--claims-duration", "7", "--claims-rate", "20", "--model", "normal"]


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "fin_kinematics", "swim", *args],
                          capture_output=True, text=True)


# -- the rule --------------------------------------------------------------------------------
@pytest.mark.parametrize("v2, v3, higher, want", [
    (1.0, 0.90, False, sc.WINS),     # lower is better, 10 % lower
    (1.0, 0.97, False, sc.TIES),
    (1.0, 1.03, False, sc.TIES),
    (1.0, 1.10, False, sc.LOSES),
    (1.0, 1.10, True, sc.WINS),      # higher is better, 10 % higher
    (1.0, 0.90, True, sc.LOSES),
    (2.0, 2.0, True, sc.TIES),
])
def test_each_outcome_is_reachable_and_maps_to_its_verdict(v2, v3, higher, want):
    r, out = sc.outcome(v2, v3, higher)
    assert out == want
    assert r == pytest.approx(v2 / v3 if higher else v3 / v2)
    assert sc.VERDICT_OF[out] == {sc.WINS: HOLDS, sc.TIES: PARTLY, sc.LOSES: FAILS}[want]


def test_the_tie_band_edges():
    assert sc.outcome(1.0, 1.0 - sc.TIE * 1.01, False)[1] == sc.WINS
    assert sc.outcome(1.0, 1.0 - sc.TIE * 0.99, False)[1] == sc.TIES
    assert sc.outcome(1.0, 1.0 + sc.TIE * 1.01, False)[1] == sc.LOSES


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf, None])
def test_the_rule_refuses_a_value_that_is_not_a_positive_number(bad):
    with pytest.raises(FinValueError, match="2-DoF value"):
        sc.outcome(bad, 1.0, True)


# -- the secant match ------------------------------------------------------------------------
def test_secant_reaches_its_tolerance_on_a_known_root():
    x, fx, n = sc.secant(lambda x: x ** 3, 1.0, 1.2, 2.0, tol=1e-4, bounds=(0.1, 5.0))
    assert abs(fx / 2.0 - 1.0) <= 1e-4
    assert x == pytest.approx(2.0 ** (1 / 3), rel=1e-4 / 3 * 1.01)
    assert n <= 2 + sc.MATCH_ITERATIONS


def test_secant_halves_a_step_past_a_limit():
    def f(x):
        if x > 1.5:
            raise LimitError("past the limit", limit="x", value=x, lower=0.0, upper=1.5)
        return x
    x, fx, _ = sc.secant(f, 1.0, 1.1, 1.45, tol=1e-6)
    assert fx == pytest.approx(1.45, rel=1e-6)


def test_secant_says_when_the_target_is_out_of_reach():
    with pytest.raises(FinValueError, match="did not reach"):
        sc.secant(lambda x: min(x, 1.0), 0.5, 0.6, 3.0, bounds=(0.1, 5.0))


# -- the command -----------------------------------------------------------------------------
@pytest.mark.slow
def test_swim_claims_writes_its_files_with_matched_runs(tmp_path):
    out = tmp_path / "claims"
    p = _cli(*SHORT, "--out", str(out))
    assert p.returncode == 0, p.stderr
    md = (out / "summary.md").read_text()
    doc = json.loads((out / "summary.json").read_text())
    ids = [c["id"] for c in doc["claims"]]
    assert ids == ["swim_speed", "cost_of_transport", "hover_drift", "emergence",
                   "turn_radius", "yaw_rate"]
    runs = doc["runs"]
    # like for like, read back from the runs themselves: the same power, the same speed
    if doc["claims"][0]["like_for_like"]:
        assert runs["3dof_same_power"]["electrical_W"] == pytest.approx(
            runs["2dof"]["electrical_W"], rel=sc.MATCH_TOL)
    if doc["claims"][1]["like_for_like"]:
        assert abs(runs["2dof_same_speed"]["speed_m_s"]) == pytest.approx(
            abs(runs["3dof_same_power"]["speed_m_s"]), rel=sc.MATCH_TOL)
    # the autonomy's cost per metre of progress, recomputed from the runs' power and speed
    cot = doc["claims"][1]["values"]
    for key, run in (("2dof", runs["2dof_same_speed"]), ("3dof", runs["3dof_same_power"])):
        assert cot[key] == pytest.approx(
            run["electrical_W"] / (run["mass_kg"] * abs(run["speed_m_s"])), rel=1e-12)
    for c in doc["claims"]:
        assert c["id"] in md and c["verdict"] in md
        if c["values"]:
            v = c["values"]
            # the verdict follows from the stored numbers by the stated rule
            r, o = sc.outcome(v["2dof"], v["3dof"], v["higher_is_better"])
            assert (r, o, sc.VERDICT_OF[o]) == (pytest.approx(v["ratio"]), v["outcome"],
                                                c["verdict"])
        else:
            assert c["verdict"] == sc.UNTESTED
    rise = next(c for c in doc["claims"] if c["id"] == "emergence")
    if rise["values"]:
        # the times of real rises from rest, within what was swum; a fin that had not risen
        # (or broke a servo limit first) has its time swum as a bound
        for key in ("2dof", "3dof"):
            t = runs[f"rise_{key}"]
            if rise["values"].get("bound") == key:
                assert rise["values"][key] == t["rise_swum_s"]
                assert t["rise_time_s"] is None or "rise_limit_broken" in t
                assert "more than" in rise["measured"]
            else:
                assert rise["values"][key] == t["rise_time_s"]
                assert 0.0 < t["rise_time_s"] <= t["rise_swum_s"] <= doc["rise_limit_s"]
    else:
        assert any(runs[f"rise_{key}"].get("rise_time_s") is None
                   or "rise_limit_broken" in runs[f"rise_{key}"] for key in ("2dof", "3dof"))
    # the turns compared at the same electrical power, scale by scale
    turns = runs["turns"]
    if doc["claims"][4]["like_for_like"]:
        for sc_ in sc.TURN_SCALES:
            assert turns[f"3dof_right_{sc_:g}"]["electrical_W"] == pytest.approx(
                turns[f"2dof_right_{sc_:g}"]["electrical_W"], rel=sc.MATCH_TOL)
    lines = p.stdout.splitlines()
    assert [line.split()[0] for line in lines[1:7]] == ids


@pytest.mark.parametrize("args, word", [
    (["--claims-duration", "0"], "--claims-duration"),
    (["--claims-duration", "nan"], "--claims-duration"),
    (["--claims-rate", "5"], "--claims-rate"),
    (["--k", "0.3"], "--k"),
    (["--right-scale", "0.5"], "--right-scale"),
    (["--claims-rise-limit", "0"], "--claims-rise-limit"),
    (["--claims-rise-limit", "4000"], "--claims-rise-limit"),
])
def test_swim_claims_refuses_bad_input_with_one_line(tmp_path, args, word):
    out = tmp_path / "never"
    p = _cli("--claims", *args, "--out", str(out))
    assert p.returncode == 2
    assert len(p.stderr.strip().splitlines()) == 1 and word in p.stderr
    assert "Traceback" not in p.stderr and not out.exists()


@pytest.mark.parametrize("opt", ["--claims-duration", "--claims-rate", "--claims-rise-limit"])
def test_claims_options_without_claims_are_refused(tmp_path, opt):
    out = tmp_path / "never"
    p = _cli(opt, "30", "--duration", "0.1", "--out", str(out))
    assert p.returncode == 2, p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and opt in p.stderr and "--claims" in p.stderr
    assert "Traceback" not in p.stderr and not out.exists()
