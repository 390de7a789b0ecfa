"""The free-swimming manta: the hull's water, the fins' water on a moving body, the floating-base
integration's symmetries and balances, and ``fin-kinematics swim``. Runs are short and coarse
(50-100 Hz) to keep the suite fast; what they check holds at any step."""

import json
import math
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

import fin_kinematics as fk
from fin_kinematics.description.parameters import default_parameters
from fin_kinematics.dynamics import FinDynamics
from fin_kinematics.dynamics.cycles import cpg_cycles
from fin_kinematics.dynamics.hydro import Water
from fin_kinematics.errors import FinValueError
from fin_kinematics.swim.gait import Gait, prescribe
from fin_kinematics.swim.hull import Hull, ellipsoid_added_mass
from fin_kinematics.swim.measures import summarize
from fin_kinematics.swim.swimmer import Swimmer
from fin_kinematics.swim.blade_water import BladeWater
from fin_kinematics.swim.water import StripWater

RHO = 1000.0


# -- the hull ------------------------------------------------------------------------------------
def test_ellipsoid_added_mass_meets_lambs_closed_forms():
    sphere = ellipsoid_added_mass(0.1, 0.1, 0.1, RHO)
    vol = 4 / 3 * math.pi * 0.1 ** 3
    assert sphere[:3] == pytest.approx([0.5 * RHO * vol] * 3, rel=1e-9)
    assert np.allclose(sphere[3:], 0.0)
    # a thin circular disc: 8/3 rho a^3 broadside, 16/45 rho a^5 about a diameter
    disc = ellipsoid_added_mass(1.0, 1.0, 1e-5, RHO)
    assert disc[2] == pytest.approx(8 / 3 * RHO, rel=1e-4)
    assert disc[3] == pytest.approx(16 / 45 * RHO, rel=1e-4)
    assert disc[4] == pytest.approx(16 / 45 * RHO, rel=1e-4)
    # a prolate spheroid (a > b = c): alpha_0 = 2 (1 - e^2) / e^3 (atanh e - e)
    a, b = 0.2, 0.05
    e = math.sqrt(1 - (b / a) ** 2)
    a0 = 2 * (1 - e * e) / e ** 3 * (math.atanh(e) - e)
    b0 = 1 / (e * e) - (1 - e * e) / (2 * e ** 3) * math.log((1 + e) / (1 - e))
    prolate = ellipsoid_added_mass(a, b, b, RHO)
    rv = RHO * 4 / 3 * math.pi * a * b * b
    assert prolate[0] == pytest.approx(a0 / (2 - a0) * rv, rel=1e-6)
    assert prolate[1] == pytest.approx(b0 / (2 - b0) * rv, rel=1e-6)
    with pytest.raises(FinValueError, match="c"):
        ellipsoid_added_mass(1.0, 1.0, 0.0)


def test_hull_drag_opposes_motion_and_buoyancy_rights_the_hull():
    hull = Hull.from_parameters(default_parameters(), buoyancy_offset=0.02)
    nu = np.array([0.3, -0.1, 0.2, 0.5, -0.4, 0.3])
    d = hull.drag(nu)
    assert np.all(d * nu < 0)
    # x: 1/2 rho C_D W H u^2 with W = 0.2, H = 0.08 (the box's front face)
    assert d[0] == pytest.approx(-0.5 * RHO * 1.05 * 0.2 * 0.08 * 0.09)
    # Kirchhoff's terms do no work; a pitched hull is pushed back level, a level one not at all
    assert nu @ hull.added_mass_coriolis(nu) == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(hull.gravity_wrench(np.eye(3)), 0.0)
    nose_up = pin.rpy.rpyToMatrix(0.0, -0.1, 0.0)  # pitch about y: nose up for negative angles
    assert hull.gravity_wrench(nose_up)[4] * -0.1 < 0
    roll = pin.rpy.rpyToMatrix(0.1, 0.0, 0.0)
    assert hull.gravity_wrench(roll)[3] < 0
    # the potential's gradient is the wrench: a small pitch's work
    p = np.zeros(3)
    e = 1e-6
    dV = hull.potential(p, pin.rpy.rpyToMatrix(0.0, 0.1 + e, 0.0)) - \
        hull.potential(p, pin.rpy.rpyToMatrix(0.0, 0.1, 0.0))
    assert -dV / e == pytest.approx(hull.gravity_wrench(pin.rpy.rpyToMatrix(0.0, 0.1, 0.0))[4],
                                    rel=1e-4)


# -- the fins' water on a moving body -----------------------------------------------------------
@pytest.fixture(scope="module")
def robot():
    return fk.load_robot()


@pytest.fixture(scope="module")
def strip(robot):
    return StripWater(robot)


@pytest.fixture(scope="module", params=["normal", "blade"])
def water(robot, request):
    """Each model of the fins' water: the normal-force strips and the blade elements."""
    return StripWater(robot) if request.param == "normal" else BladeWater(robot)


@pytest.fixture(scope="module")
def fins(robot, strip):
    gait = Gait(cpg_cycles(f=1.0, samples_per_cycle=32), k=0.4)
    return prescribe(robot, strip.model, gait, 32.0, 1.0)


def _to_fin_model(strip, dyn, x, side_prefix):
    """A fixed-base model vector as one of FinDynamics's (the fin's own joints)."""
    out = np.zeros(dyn.model.nv)
    m, fm = strip.model, dyn.model
    for j in range(1, fm.njoints):
        n = fm.names[j]
        if n.startswith(side_prefix) and m.existJointName(n):
            out[fm.joints[j].idx_v] = x[m.joints[m.getJointId(n)].idx_v]
    return out


@pytest.mark.parametrize("U", [0.0, 0.4])
def test_fin_loads_are_the_strip_models_for_a_body_held_or_swimming_straight(robot, water, fins,
                                                                             U):
    strip = water
    dyn = FinDynamics(robot.left, water=Water(forward_speed=U, model=strip.water.model))
    nu = np.array([U, 0, 0, 0, 0, 0])
    for i in (3, 11, 20):
        q, v, a = fins.q[i], fins.v[i], fins.a[i]
        mine = strip.loads(q, v, a, nu, np.zeros(6))["left"]
        qd = np.array(pin.neutral(dyn.model))
        for j in range(1, dyn.model.njoints):
            n = dyn.model.names[j]
            if strip.model.existJointName(n):
                jj = strip.model.joints[strip.model.getJointId(n)]
                qd[dyn.model.joints[j].idx_q] = q[jj.idx_q]
        vd = _to_fin_model(strip, dyn, v, "left_")
        ad = _to_fin_model(strip, dyn, a, "left_")
        Q, power = dyn.water_loads(qd, vd, ad)
        assert _to_fin_model(strip, dyn, mine.joint, "left_") == pytest.approx(Q, abs=1e-12)
        if U == 0.0:
            assert mine.power == pytest.approx(power, abs=1e-12)


def test_fin_loads_virtual_work_added_mass_and_mirror(water, fins):
    strip = water
    rng = np.random.default_rng(4)
    for i in (5, 17):
        q, v, a = fins.q[i], fins.v[i], fins.a[i]
        nu = rng.normal(scale=0.3, size=6)
        nd = rng.normal(scale=2.0, size=6)
        loads = strip.loads(q, v, a, nu, nd)
        zero = strip.loads(q, v, a, nu, np.zeros(6))
        for side, L in loads.items():
            # the panels' power is the generalized forces' on the body's and the joints' rates
            assert L.power == pytest.approx(nu @ L.wrench + v @ L.joint, rel=1e-10, abs=1e-12)
            # the loads are linear in the body's acceleration, with the added mass as slope
            assert zero[side].at(nd).wrench == pytest.approx(L.wrench, rel=1e-9, abs=1e-12)
            assert zero[side].at(nd).joint == pytest.approx(L.joint, rel=1e-9, abs=1e-12)
            assert np.allclose(L.added_mass, L.added_mass.T)
            assert np.all(np.linalg.eigvalsh(L.added_mass) > -1e-12)
    # both fins on the same gait with the body still: mirror images through y = 0
    q, v, a = fins.q[9], fins.v[9], fins.a[9]
    L = strip.loads(q, v, a, np.zeros(6), np.zeros(6))
    mirror = np.array([1, -1, 1, -1, 1, -1])
    assert L["right"].wrench == pytest.approx(mirror * L["left"].wrench, abs=1e-12)
    assert abs(L["left"].wrench[2]) > 1e-3


_FIELDS = ("joint", "wrench", "added_mass", "joint_added_mass")


def _same_loads(a, b, rel=1e-10):
    """Both fins' FinLoads alike to ``rel`` of each array's largest entry."""
    for side in ("left", "right"):
        for f in _FIELDS:
            x, y = getattr(a[side], f), getattr(b[side], f)
            assert np.abs(x - y).max() <= rel * np.abs(y).max(), (side, f)
        assert a[side].power == pytest.approx(b[side].power, rel=rel)


@pytest.mark.parametrize("choice", [{}, {"tip": "rigid"}, {"added_mass": False},
                                    {"planform": "tip"}])
def test_blade_water_fast_path_is_its_reference_path(robot, fins, choice):
    """BladeWater.loads (strip components in their own axes, maps fixed per configuration and
    reused at the same q) against reference_loads (each force as a vector at its point)."""
    water = BladeWater(robot, Water(**choice))
    rng = np.random.default_rng(11)
    for i in (0, 3, 3, 11, 3, 20, 27):  # a configuration again, after others and in a row
        q, v, a = fins.q[i], fins.v[i], fins.a[i]
        nu, nd = rng.normal(scale=0.3, size=6), rng.normal(scale=2.0, size=6)
        _same_loads(water.loads(q, v, a, nu, nd), water.reference_loads(q, v, a, nu, nd))
    # a soft plate bends further and takes more secant steps: still the same loads
    soft = BladeWater(robot, Water(plate_modulus=2e8, **choice))
    q, v, a = fins.q[7], fins.v[7], fins.a[7]
    nu = np.array([0.3, 0.05, -0.1, 0.4, -0.3, 0.2])
    _same_loads(soft.loads(q, v, a, nu, np.zeros(6)),
                soft.reference_loads(q, v, a, nu, np.zeros(6)))


class _ReferenceWater:
    """A BladeWater answering through its reference path."""

    def __init__(self, water):
        self.model, self.water, self._w = water.model, water.water, water

    def loads(self, *args):
        return self._w.reference_loads(*args)


def test_a_swim_on_the_fast_blade_water_is_the_reference_paths(robot):
    """A short run at the benchmark's step (Heun's stage and step end at one configuration)
    with the fast path and with the reference path: the same trajectory and torques."""
    water = BladeWater(robot)
    gait = Gait(cpg_cycles(1.0, math.radians(60), math.radians(25), 1, 500), k=0.4)
    fast = Swimmer(robot, water).run(gait, 0.1, 500.0)
    ref = Swimmer(robot, _ReferenceWater(water)).run(gait, 0.1, 500.0)
    assert np.abs(fast.velocity).max() > 1e-3  # it moves
    for name in ("position", "orientation", "velocity", "acceleration", "water_power",
                 "servo_power", "kinetic"):
        x, y = getattr(fast, name), getattr(ref, name)
        assert np.abs(x - y).max() <= 1e-10 * np.abs(y).max(), name
    for side in ("left", "right"):
        assert np.abs(fast.tau[side] - ref.tau[side]).max() <= \
            1e-10 * np.abs(ref.tau[side]).max()
        assert np.abs(fast.fin_wrench[side] - ref.fin_wrench[side]).max() <= \
            1e-10 * np.abs(ref.fin_wrench[side]).max()


# -- swimming ----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def swimmer(robot, water):
    return Swimmer(robot, water)


def _gait(f=1.0, alpha=30.0, beta=15.0, **kw):
    return Gait(cpg_cycles(f, math.radians(alpha), math.radians(beta), 1, 16), k=0.4, **kw)


def test_fins_still_and_no_offset_the_body_stays_put(robot, water):
    hull = Hull.from_parameters(default_parameters(), buoyancy_offset=0.0)
    run = Swimmer(robot, water, hull).run(_gait(scale=(0.0, 0.0)), 2.0, 50.0)
    assert np.abs(run.position).max() < 1e-12
    assert np.abs(run.rpy).max() < 1e-12
    assert np.abs(run.velocity).max() < 1e-12


def test_a_symmetric_gait_swims_straight_for_10_s(swimmer):
    run = swimmer.run(_gait(), 10.0, 50.0)
    assert run.position[-1, 0] > 1.0  # it swims
    assert np.abs(run.rpy[:, 0]).max() < 1e-6  # roll
    assert np.abs(run.rpy[:, 2]).max() < 1e-6  # yaw
    assert np.abs(run.position[:, 1]).max() < 1e-6


def test_mirrored_asymmetric_gaits_turn_opposite_ways_alike(swimmer):
    gait = _gait(scale=(1.0, 0.5))
    a = swimmer.run(gait, 3.0, 50.0)
    b = swimmer.run(gait.mirrored(), 3.0, 50.0)
    assert abs(math.degrees(a.rpy[-1, 2])) > 1.0  # it turns
    assert b.rpy[:, 2] == pytest.approx(-a.rpy[:, 2], abs=1e-9)
    assert b.rpy[:, 0] == pytest.approx(-a.rpy[:, 0], abs=1e-9)
    assert b.position[:, 1] == pytest.approx(-a.position[:, 1], abs=1e-9)
    assert b.position[:, [0, 2]] == pytest.approx(a.position[:, [0, 2]], abs=1e-9)
    sa, sb = summarize(a), summarize(b)
    assert sa.yaw_rate == pytest.approx(-sb.yaw_rate, rel=1e-6)
    assert sa.turn_radius == pytest.approx(sb.turn_radius, rel=1e-6)


def test_steady_swimming_mean_thrust_equals_mean_drag(robot, water):
    hull = Hull.from_parameters(default_parameters(), buoyancy_offset=0.05)
    run = Swimmer(robot, water, hull).run(_gait(), 12.0, 50.0)
    s = summarize(run)
    assert s.steady and s.window == pytest.approx(6.0)
    assert s.mean_drag > 0.5
    assert s.mean_thrust == pytest.approx(s.mean_drag, rel=0.02)


def test_servo_work_is_water_work_plus_energy(swimmer):
    run = swimmer.run(_gait(f=1.0, alpha=40, beta=20), 2.0, 100.0)
    servo = np.trapezoid(run.servo_power, run.t)
    water = -np.trapezoid(run.water_power + run.drag_power, run.t)
    stored = (run.kinetic[-1] - run.kinetic[0]) + (run.potential[-1] - run.potential[0])
    assert servo > 1.0 and water > 0.5
    assert servo == pytest.approx(water + stored, rel=2e-3)


def test_bad_gaits_are_refused(swimmer):
    with pytest.raises(FinValueError, match="right scale"):
        _gait(scale=(1.0, 1.5))
    with pytest.raises(FinValueError, match="duration"):
        swimmer.run(_gait(), 0.0)
    with pytest.raises(FinValueError, match="integrator"):
        swimmer.run(_gait(), 1.0, integrator="rk9")


# -- the command line ----------------------------------------------------------------------------
def _cli(*args):
    return subprocess.run([sys.executable, "-m", "fin_kinematics", "swim", *args],
                          capture_output=True, text=True)


def test_cli_swim_json_and_out(tmp_path):
    out = tmp_path / "run"
    r = _cli("--f", "0.3", "--alpha-max", "30", "--beta-max", "15", "--k", "0.4",
             "--right-scale", "0.5", "--duration", "2", "--rate", "50", "--json",
             "--out", str(out))
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    for key in ("speed_m_s", "heave_amplitude_m", "pitch_amplitude_deg", "roll_amplitude_deg",
                "cost_of_transport", "turn_radius_m", "yaw_rate_deg_s", "rise_time_s",
                "station_drift_m"):
        assert key in d
    assert d["yaw_rate_deg_s"] != 0.0 and d["turn_radius_m"] > 0
    assert d["water_model"] == "blade"  # the default
    assert sorted(p.name for p in out.iterdir()) == ["path.png", "speed.png", "summary.json",
                                                     "swim.html", "trajectory.csv"]
    rows = (out / "trajectory.csv").read_text().splitlines()
    assert len(rows) == 2 + 100 and rows[0].startswith("t_s,x_m,y_m,z_m,qx,qy,qz,qw")


def test_cli_swim_model_normal_is_the_strip_model():
    args = ("--f", "0.3", "--alpha-max", "30", "--beta-max", "15", "--k", "0.4", "--duration",
            "1", "--rate", "50", "--json")
    runs = {m: _cli(*args, "--model", m) for m in ("normal", "blade")}
    assert all(r.returncode == 0 for r in runs.values()), [r.stderr for r in runs.values()]
    d = {m: json.loads(r.stdout) for m, r in runs.items()}
    assert d["normal"]["water_model"] == "normal" and d["blade"]["water_model"] == "blade"
    assert d["normal"]["speed_m_s"] != d["blade"]["speed_m_s"]


@pytest.mark.parametrize("args, word", [
    (("--duration", "0"), "--duration"),
    (("--left-scale", "2"), "--left-scale"),
    (("--input", "natural", "--lag", "90"), "--lag"),
    (("--scenario", "2", "--k", "0.5"), "--k"),
    (("--f", "1", "--duration", "1"), "speed"),  # a servo's speed limit (--clip meets it)
    (("--f", "1", "--duration", "1", "--rate", "50", "--clip"), "torque"),  # its torque limit
])
def test_cli_swim_bad_input_is_one_line_and_writes_nothing(tmp_path, args, word):
    out = tmp_path / "never"
    r = _cli(*args, "--out", str(out))
    assert r.returncode == 2
    lines = [x for x in r.stderr.strip().splitlines()
             if not x.startswith("fin-kinematics swim: warning:")]  # --clip says it slowed
    assert len(lines) == 1 and word in lines[0] and "Traceback" not in r.stderr
    assert not out.exists()


def test_mujocos_multibody_swims_the_same_path_over_10_s(robot, strip):
    """The body's motion with MuJoCo's mass matrix and bias forces (the shipped MJCF with a free
    joint) and the same water: the paths agree within 5 % of the distance swum over 10 s (they
    agree to 1e-6 of it: the MJCF comes from the same xacro as the URDF)."""
    pytest.importorskip("mujoco")
    from fin_kinematics.swim.crosscheck import MujocoSwimmer
    gait = _gait(scale=(1.0, 0.6))
    a = Swimmer(robot, strip).run(gait, 10.0, 50.0)
    b = MujocoSwimmer(robot, strip).run(gait, 10.0, 50.0)
    path = np.trapezoid(np.linalg.norm(a.world_velocity, axis=1), a.t)
    assert path > 1.0 and abs(a.rpy[-1, 2]) > 1.0  # it swims and turns (rad)
    gap = np.linalg.norm(a.position - b.position, axis=1).max()
    assert gap < 1e-6 * path
    assert np.abs(a.rpy - b.rpy).max() < 1e-6 * np.abs(a.rpy).max()


class _DryFins:
    """A :class:`FinWater` with no loads: the fins out of the water's reach (the interface
    taking another model)."""

    def __init__(self, model):
        self.model = model

    def loads(self, q, v, a, body_velocity, body_acceleration):
        from fin_kinematics.swim.water import FinLoads
        nv = self.model.nv
        zero = FinLoads(np.zeros(nv), np.zeros(6), 0.0, np.zeros((6, 6)), np.zeros((nv, 6)))
        return {"left": zero, "right": zero}


def test_rise_time_is_the_closed_form_of_a_buoyant_body_against_quadratic_drag(robot, strip):
    """Fins still and dry, 2 N of excess buoyancy: (m + A33) z'' = B − k z'², so
    z = m'/k ln cosh(t √(B k)/m') and 1 m is reached at m'/√(B k) · acosh(e^(k/m'))."""
    B = 2.0
    hull = Hull.from_parameters(default_parameters(), buoyancy_excess=B, buoyancy_offset=0.0)
    swimmer = Swimmer(robot, _DryFins(strip.model), hull)
    run = swimmer.run(_gait(scale=(0.0, 0.0)), 6.0, 100.0)
    m = swimmer.mass + hull.added_mass_matrix[2, 2]
    k = 0.5 * RHO * 1.28 * 0.4 * 0.2  # the hull's heave drag: C_D = 1.28 on L x W
    t1 = m / math.sqrt(B * k) * math.acosh(math.exp(k / m))
    rise = summarize(run).rise_time
    assert rise is not None and abs(rise - t1) < run.step + 2e-3 * t1


def test_slowing_a_gait_by_its_slowdown_meets_the_servo_limits_exactly(robot, strip):
    from fin_kinematics.compliant import CompliantJoint
    from fin_kinematics.servos import load_servos
    from fin_kinematics.swim.servo_limits import slowdown, slowed
    servos = load_servos()
    cj = CompliantJoint.from_parameters(default_parameters())
    gait = Gait(cpg_cycles(1.0, math.radians(60), math.radians(25), 1, 64), k=1.0)
    s, why = slowdown(prescribe(robot, strip.model, gait, 64.0, 1.0), servos, cj)
    assert s > 1.2 and "servo" in why
    # the slowed gait, solved again at the same samples per period: at the limit, not beyond
    again = prescribe(robot, strip.model, slowed(gait, s), 64.0 / s, 1.0)
    assert slowdown(again, servos, cj)[0] == pytest.approx(1.0, abs=1e-6)
