"""The fin's clearance to the body hull: the hull the URDF declares is the manta's, the signed
distance is a box's, and the clearance of a solved fin is that of the corners of the links that move
with theta_1 and Psi (lateral link, the three PETG segments) and of the tip."""

import math
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

import fin_kinematics as fk
from fin_kinematics.body import BodyClearance, shape_corners, signed_distance
from fin_kinematics.description.parameters import default_parameters
from fin_kinematics.description.urdf import read_body_hull
from fin_kinematics.paths import MANTA_URDF_PATH


def _clearance(fin):
    return BodyClearance(fin.model, fin.urdf_xml, read_body_hull(fin.urdf_xml, fin.prefix),
                         fin.prefix)


def test_the_fin_declares_the_manta_hull():
    p = default_parameters()
    robot = fk.load_robot()
    box = next(c for c in ET.parse(MANTA_URDF_PATH).getroot().iter("collision")
               if c.get("name") == "body_hull")
    size = np.array([float(v) for v in box.find("geometry/box").get("size").split()])
    for fin in (robot.left, robot.right, fk.load()):
        c = _clearance(fin)
        np.testing.assert_allclose(c.half, 0.5 * size, atol=1e-15)
        np.testing.assert_allclose(c.half, [p["body_half_length"], p["body_half_width"],
                                            p["body_half_height"]], atol=1e-15)
    for fin in (robot.left, robot.right):  # in the robot, the hull is base_link's box
        np.testing.assert_allclose(_clearance(fin).center, 0.0, atol=1e-15)
    single = _clearance(fk.load())  # the single fin: its side body_clearance inboard of joint I
    assert single.center[1] + single.half[1] == pytest.approx(-p["body_clearance"])


def test_signed_distance_is_a_boxes():
    rng = np.random.default_rng(1)
    center, half = np.array([0.1, -0.2, 0.05]), np.array([0.2, 0.1, 0.04])
    R = pin.rpy.rpyToMatrix(0.3, -0.2, 0.5)
    points = center + rng.uniform(-0.5, 0.5, (400, 3))
    d = signed_distance(points, center, R, half)
    local = (points - center) @ R
    for p, di in zip(local, d):
        inside = np.all(np.abs(p) <= half)
        nearest = np.clip(p, -half, half)
        if inside:
            assert di == pytest.approx(-np.min(half - np.abs(p)), abs=1e-15)
        else:
            assert di == pytest.approx(np.linalg.norm(p - nearest), abs=1e-15)


def test_shape_corners_bound_the_tip_segment():
    fin = fk.load()
    corners = shape_corners(fin.urdf_xml, "compliant_3")
    p = default_parameters()
    assert corners.shape == (8, 3)
    np.testing.assert_allclose(corners.max(axis=0), [p["leading_edge"], p["H3"],
                                                     0.5 * p["petg_thickness"] + p["rib_size"]])
    assert corners[:, 0].min() == pytest.approx(p["leading_edge"] - p["tip_chord"], abs=1e-3)


def test_clearance_of_solved_fins_planar_general_and_batched():
    robot = fk.load_robot()
    rng = np.random.default_rng(5)
    for fin in (fk.load(), robot.left, robot.right):
        c = _clearance(fin)
        assert c.planar  # every fin of the xacro turns its tip segment about x
        t1 = rng.uniform(-1.5, 1.5, 40)
        psi = rng.uniform(-0.78, 0.78, 40)
        got = []
        for a, b in zip(t1, psi):
            s = fin.solve(a, a + 0.1, b, check_limits=False)
            points = c.points(a, b)
            np.testing.assert_allclose(points[-1], s.tip, atol=1e-15)
            general = signed_distance(points, c.center, c.rotation, c.half).min()
            assert c.clearance(a, b) == pytest.approx(general, abs=1e-13)
            got.append(c.clearance(a, b))
        np.testing.assert_allclose(c.clearance_batch(t1, psi), got, atol=1e-13)
        assert min(got) > 0.035  # the default hull is out of the fin's reach (the lateral
        # link's hub, 8 mm inboard of the motor axis, comes nearest: 38.7 mm)


def test_a_thick_hull_is_entered_when_the_fin_curls_over():
    urdf = fk.load().urdf_xml.replace('size="0.4 0.2 0.08"', 'size="0.4 0.2 1.0"')
    fin = fk.Fin(urdf)
    c = _clearance(fin)
    curled = fin.solve(1.5, 1.5, 0.78, check_limits=False)  # the tip passes y = -220 mm
    assert curled.tip[1] < -0.2 and c.clearance(1.5, 0.78) < -0.02  # 25 mm from the far side
    general = signed_distance(c.points(1.5, 0.78), c.center, c.rotation, c.half).min()
    assert c.clearance(1.5, 0.78) == pytest.approx(general, abs=1e-13)
    q = default_parameters()  # at rest, the tip segment's root corners face the hull's side
    tip_segment = c.points(0.0, 0.0)[c.point_joints == 3]
    assert signed_distance(tip_segment, c.center, c.rotation, c.half).min() == pytest.approx(
        q["body_clearance"] + q["L1"] + q["H1"] + q["H2"] + 0.5 * q["collision_gap"], abs=1e-12)
    # and the lateral link's hub, on the motor axis, is nearer still
    hub = shape_corners(fin.urdf_xml, "lateral_link")[:, 1].min()
    assert c.clearance(0.0, 0.0) == pytest.approx(q["body_clearance"] + hub, abs=1e-12)


def test_every_link_on_theta_1_and_psi_is_checked():
    fin = fk.load()
    c = _clearance(fin)
    data = fin.model.createData()
    q = fin.solve(0.7, 0.9, 0.5, check_limits=False).q
    pin.framesForwardKinematics(fin.model, data, q)
    points = c.points(0.7, 0.5)
    for k, link in enumerate(("lateral_link", "compliant_1", "compliant_2", "compliant_3")):
        M = data.oMf[fin.model.getFrameId(link)]
        np.testing.assert_allclose(points[c.point_joints == k][:8],
                                   shape_corners(fin.urdf_xml, link) @ M.rotation.T
                                   + M.translation, atol=1e-14)
    # a small hull around a corner of the first PETG segment, far from the tip segment: entered
    corner = c.points(0.0, 0.0)[c.point_joints == 1][-1]
    assert c.points(0.0, 0.0)[c.point_joints == 3][:, 1].min() - corner[1] > 0.02
    x, y, z = corner
    fin = fk.Fin(fin.urdf_xml.replace('size="0.4 0.2 0.08" xyz="-0.086 -0.15000000000000002 0"',
                                      f'size="0.004 0.004 0.004" xyz="{x} {y} {z}"'))
    with pytest.raises(fk.LimitError) as e:
        fin.solve(0.0, 0.0, 0.0)
    assert e.value.limit == "body_clearance" and e.value.value == pytest.approx(-0.002, abs=1e-9)
    assert fin.body.clearance(0.0, 0.0) == pytest.approx(-0.002, abs=1e-12)
    assert fin.solve(0.2, 0.2, 0.0).feasible  # turned away, it is clear


def test_the_quick_test_agrees_with_the_clearance():
    for size in ("0.4 0.2 0.08", "0.4 0.2 1.0", "0.4 0.6 0.5", "0.4 0.4 0.08", "0.4 0.5 0.3"):
        fin = fk.Fin(fk.load().urdf_xml.replace('size="0.4 0.2 0.08"', f'size="{size}"'))
        c = _clearance(fin)
        rng = np.random.default_rng(2)
        t1, psi = rng.uniform(-1.6, 1.6, 300), rng.uniform(-0.8, 0.8, 300)
        d = c.clearance_batch(t1, psi)
        assert [c.clear(a, b) for a, b in zip(t1, psi)] == (d >= 0.0).tolist()
        if size != "0.4 0.2 0.08":
            assert (d < 0).any()  # thicker hulls are entered


def _thick(height=1.0):
    """The default fin beside a hull 1 m thick: its curled tip segment enters it."""
    return fk.Fin(fk.load().urdf_xml.replace('size="0.4 0.2 0.08"', f'size="0.4 0.2 {height}"'))


def test_body_clearance_is_a_limit_of_every_solve():
    fin = fk.load()
    s = fin.solve(0.3, 0.5, 0.2)
    check = s.limits["body_clearance"]
    assert check.ok and check.limit.lower == 0.0 and check.limit.unit == "m"
    assert s.margins["body_clearance"] == pytest.approx(fin.body_clearance(0.3, 0.2), abs=0)
    assert check.value == pytest.approx(signed_distance(
        fin.body.points(0.3, 0.2), fin.body.center, fin.body.rotation, fin.body.half).min(),
        abs=1e-13)
    thick = _thick()
    with pytest.raises(fk.LimitError) as e:
        thick.solve(1.5, 1.5, 0.78)
    err = e.value
    assert err.limit == "body_clearance" and err.value < -0.02 and err.lower == 0.0
    assert "body_clearance" in str(err) and "mm" in str(err)
    flagged = thick.solve(1.5, 1.5, 0.78, check_limits=False)
    assert flagged.violations == ["body_clearance"] and flagged.residual <= 1e-12
    assert thick.solve(1.5, 1.5, 0.2).feasible  # less bent, the segment stays above the hull


def test_a_fin_without_a_body_has_an_infinite_clearance(tmp_path):
    urdf = "\n".join(line for line in fk.load().urdf_xml.splitlines()
                     if "fin:body_hull" not in line)
    fin = fk.Fin(urdf)
    assert fin.body is None
    s = fin.solve(0.3, 0.5, 0.2)
    assert s.limits["body_clearance"].value == np.inf and s.feasible
    assert np.all(np.isinf(fin.body_clearances([0.1, 0.2], 0.3)))


def test_trajectories_and_sweeps_carry_the_body_clearance():
    from fin_kinematics.workspace import servo_sweep
    thick = _thick()
    tr = fk.scenario(2).solve(thick)
    np.testing.assert_allclose(tr.margins["body_clearance"],
                               [thick.body_clearance(a, b) for a, b in zip(tr.theta_1, tr.psi)],
                               atol=0)
    t1 = np.linspace(-1.5, 1.5, 13)
    psi = np.linspace(-0.78, 0.78, 7)
    for fin, binds in ((fk.load(), False), (thick, True)):
        sw = servo_sweep(fin, t1, t1, psi)
        T1, _, PS = np.meshgrid(t1, t1, psi, indexing="ij")
        np.testing.assert_allclose(sw.margins["body_clearance"], fin.body_clearances(T1, PS),
                                   atol=1e-13)
        assert (sw.failing == "body_clearance").any() == binds
        i = np.argwhere(sw.failing == "body_clearance")
        for a, b, c in i[:5]:  # each such point is one Fin.solve refuses for that limit
            with pytest.raises(fk.LimitError, match="body_clearance"):
                fin.solve(float(t1[a]), float(t1[b]), float(psi[c]))


@pytest.mark.slow
def test_the_readme_reports_what_the_limit_does_to_the_tip_cloud():
    """The numbers of the "The body as a limit" paragraph (docs/simulate.md), computed."""
    from pathlib import Path

    from fin_kinematics.workspace import tip_cloud
    from fin_kinematics.workspace.region import beta_range
    text = (Path(__file__).resolve().parents[1] / "docs" / "simulate.md").read_text()
    section = " ".join(text[text.index("**The body as a limit.**"):].split("\n\n")[0].split())
    fin, thick = fk.load(), _thick()
    cloud, cut = tip_cloud(fin, psi="range"), tip_cloud(thick, psi="range")
    assert len(cloud) == cloud.grid_points // 121 == 3751  # every (theta_1, Psi) pair
    assert f"keeps its {len(cloud)} (θ1, Ψ) pairs" in section
    assert f"y = −{-cloud.points[:, 1].min() * 1e3:.0f} mm" in section
    assert f"(by {len(cloud) - len(cut)} pairs" in section and len(cut) < len(cloud)
    for f in (fin, thick):
        assert f"β_max stays {math.degrees(beta_range(f, 0.0).beta_max):.2f}°" in section
    c = fin.body
    d = signed_distance(np.array([c.points(a, b) for a, b in zip(cloud.theta_1, cloud.psi)]),
                        c.center, c.rotation, c.half)
    nearest = [d[:, c.point_joints == k].min() * 1e3 for k in range(4)]
    assert d.min() * 1e3 == pytest.approx(nearest[0])  # the lateral link's hub
    assert f"comes nearest ({nearest[0]:.1f} mm)" in section
    assert f"at least {math.floor(nearest[3])} mm" in section
    assert f"the inner PETG segments {math.floor(min(nearest[1:3]))} mm" in section
