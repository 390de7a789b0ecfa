"""The manta robot: a hull and two fins from the macro, generated and not stale, valid for
check_urdf, Drake and MuJoCo, both loops closing, the right fin the left one's mirror image, and
swimming with a phase lag and an amplitude per side."""

import math
import shutil
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import fin_kinematics as fk
from fin_kinematics.description.generate import default_manta_mjcf, default_manta_urdf
from fin_kinematics.description.meshes import body_hull_mesh
from fin_kinematics.description.parameters import resolve_parameters
from fin_kinematics.description.urdf import DRAKE_NS, FIN_NS
from fin_kinematics.paths import MANTA_MJCF_PATH, MANTA_URDF_PATH, MESH_DIR

PASSIVE = ("theta_2", "dz_3", "dz_4")
MIRROR = np.array([1.0, -1.0, 1.0])


@pytest.fixture(scope="module")
def robot():
    return fk.load_robot()


def test_committed_robot_files_are_not_stale():
    assert MANTA_URDF_PATH.read_text() == default_manta_urdf(), (
        "urdf/manta.urdf is stale: run `python -m fin_kinematics.description.generate`")
    assert MANTA_MJCF_PATH.read_text() == default_manta_mjcf(), (
        "mjcf/manta.xml is stale: run `python -m fin_kinematics.description.generate`")
    from trimesh.exchange.stl import export_stl
    assert (MESH_DIR / "body" / "hull.stl").read_bytes() == \
        export_stl(body_hull_mesh(resolve_parameters())), "meshes/body/hull.stl is stale"


def test_each_fin_declares_its_loop_and_the_mujoco_block_survives():
    root = ET.parse(MANTA_URDF_PATH).getroot()
    balls = root.findall(f"{{{DRAKE_NS}}}ball_constraint")
    assert sorted(b.find(f"{{{DRAKE_NS}}}ball_constraint_body_A").get("name") for b in balls) \
        == ["left_rear_link", "right_rear_link"]
    assert sorted(j.get("frame_m") for j in root.findall(f"{{{FIN_NS}}}ball_joint")) == \
        ["left_ball_m", "right_ball_m"]
    assert root.find("mujoco/compiler").get("fusestatic") == "false"
    mujoco = pytest.importorskip("mujoco")
    m = mujoco.MjModel.from_xml_path(str(MANTA_URDF_PATH))  # MuJoCo compiling the URDF itself
    bodies = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, i) for i in range(m.nbody)}
    for side in ("left_", "right_"):
        assert {side + n for n in ("ball_m", "ball_n", "fin_tip")} <= bodies
    if int(mujoco.__version__.split(".")[0]) >= 4:
        assert m.nmesh == 21  # ten links per fin and the hull
    else:
        # MuJoCo 3 names a URDF's meshes by file name and keeps the first of each name: the
        # right fin takes the left fin's meshes (docs/simulate.md says so: use mjcf/manta.xml)
        assert m.nmesh == 11
    mjcf = mujoco.MjModel.from_xml_path(str(MANTA_MJCF_PATH))  # the generated MJCF, any version
    assert mjcf.nmesh == 21


@pytest.mark.skipif(shutil.which("check_urdf") is None, reason="check_urdf not installed")
def test_check_urdf_accepts_the_robot():
    out = subprocess.run(["check_urdf", str(MANTA_URDF_PATH)], capture_output=True, text=True)
    assert out.returncode == 0 and "Successfully Parsed XML" in out.stdout, out.stderr
    assert "root Link: base_link has 2 child(ren)" in out.stdout


def test_both_fins_close_and_the_right_mirrors_the_left(robot):
    rng = np.random.default_rng(3)
    solved = 0
    while solved < 30:
        t1, t5 = rng.uniform(-1.2, 1.2, 2)
        psi = rng.uniform(-0.7, 0.7)
        try:
            left = robot.left.solve(t1, t5, psi)
        except fk.FinError:
            continue
        right = robot.right.solve(t1, t5, psi)
        assert left.residual <= 1e-12 and right.residual <= 1e-12
        for n in (*PASSIVE, "ball_tilt"):
            assert getattr(right, n) == pytest.approx(getattr(left, n), abs=1e-12)
        np.testing.assert_allclose(right.tip, left.tip * MIRROR, atol=1e-12)
        for frame in ("ball_m", "ball_n", "compliant_3"):
            np.testing.assert_allclose(robot.right.frame_position(right.q, frame),
                                       robot.left.frame_position(left.q, frame) * MIRROR,
                                       atol=1e-12)
        both = robot.solve((t1, t5, psi))
        np.testing.assert_allclose(robot.left.frame_position(both.q, "fin_tip"), left.tip,
                                   atol=1e-12)
        np.testing.assert_allclose(robot.right.frame_position(both.q, "fin_tip"), right.tip,
                                   atol=1e-12)
        solved += 1
    # the fins sit beside the hull, outboard of their servos
    p = resolve_parameters()
    rest = robot.left.solve(0.0, 0.0)
    assert robot.left.frame_position(rest.q, "fin_base")[1] == \
        pytest.approx(p["body_half_width"] + p["body_clearance"])


def test_swimming_straight_and_turning(robot):
    straight = robot.swim(fk.cpg(), k=0.4)
    np.testing.assert_allclose(straight.right.tip, straight.left.tip * MIRROR, atol=1e-12)
    motion = fk.cpg(f=0.25, duration=6.0)  # a 4 s period: half a cycle is 200 samples
    turn = robot.swim(motion, k=0.4, phase=math.pi, amplitude=(1.0, 0.5))
    half = 200
    # the right fin lags half a cycle, at half the amplitude
    np.testing.assert_allclose(turn.right.alpha[half:], 0.5 * turn.left.alpha[:-half], atol=1e-9)
    np.testing.assert_allclose(turn.right.beta[half:], 0.5 * turn.left.beta[:-half], atol=1e-9)
    assert np.ptp(turn.right.tip[:, 2]) < 0.75 * np.ptp(turn.left.tip[:, 2])
    assert turn.q.shape == (len(turn), robot.model.nq)
    i = len(turn) // 3
    np.testing.assert_allclose(robot.right.frame_position(turn.q[i], "fin_tip"),
                               turn.right.tip[i], atol=1e-12)
    with pytest.raises(fk.FinValueError, match="amplitude right"):
        robot.swim(fk.cpg(), amplitude=(1.0, 1.5))
    with pytest.raises(fk.FinValueError, match="periodic"):
        robot.swim(fk.natural(), phase=0.5)


def test_drake_registers_both_ball_joints_and_closes_both_loops():
    pytest.importorskip("pydrake")
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder

    from fin_kinematics.sim import drake as fdrake
    builder = DiagramBuilder()
    plant, scene_graph = fdrake.add_fin(builder, MANTA_URDF_PATH)
    assert plant.num_constraints() == 2 + 4  # a ball joint and two couplers per fin
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    pc = plant.GetMyMutableContextFromRoot(context)
    servos = {"left_": (0.3, 0.6, 0.3), "right_": (-0.2, 0.1, -0.4)}
    for prefix, (t1, t5, psi) in servos.items():
        fdrake.hold(plant, pc, t1, t5, psi, prefix)
    simulator.AdvanceTo(0.5)
    robot = fk.load_robot()
    for prefix, fin in (("left_", robot.left), ("right_", robot.right)):
        expected = fin.solve(*servos[prefix])
        j = fdrake.joint_values(plant, plant.GetMyContextFromRoot(context), prefix)
        for n in PASSIVE:
            assert j[n] == pytest.approx(getattr(expected, n), abs=1e-6), (prefix, n)
    assert fdrake.penetrations(scene_graph, context) == []


def test_mujoco_holds_both_fins_and_nothing_touches_while_swimming(robot):
    mujoco = pytest.importorskip("mujoco")
    from fin_kinematics.sim import mujoco as fsim
    m = fsim.load_model(MANTA_MJCF_PATH, gravity=False)
    assert (m.nu, m.neq) == (6, 2 + 4)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    servos = {"left_": (0.3, 0.6, 0.3), "right_": (-0.2, 0.1, -0.4)}
    for prefix, s in servos.items():
        fsim.hold(m, d, *s, prefix=prefix)
    fsim.settle(m, d, duration=4.0)
    for prefix, fin in (("left_", robot.left), ("right_", robot.right)):
        expected = fin.solve(*servos[prefix])
        j = fsim.joint_values(m, d, prefix)
        for n in PASSIVE:
            assert j[n] == pytest.approx(getattr(expected, n), abs=1e-5), (prefix, n)
    swim = robot.swim(fk.cpg(), k=0.4, phase=math.pi / 2, amplitude=(1.0, 0.6))
    for i in range(0, len(swim), 3):
        for prefix, tr in (("left_", swim.left), ("right_", swim.right)):
            fsim.set_pose(m, d, dict(theta_1=tr.theta_1[i], theta_5=tr.theta_5[i],
                                     psi=tr.psi[i], theta_2=tr.theta_2[i], dz_3=tr.dz_3[i],
                                     dz_4=tr.dz_4[i], spin=tr.spin[i]), prefix)
        assert d.ncon == 0, (i, fsim.contacts(m, d))
        np.testing.assert_allclose(fsim.site_position(m, d, "right_fin_tip"), swim.right.tip[i],
                                   atol=1e-12)


# -- the robot built straight from its parameters ------------------------------------------------

#: Drawn for the random robots: the shapes of test_variant.DRAW and the hull's sizes and mass.
ROBOT_DRAW = {"body_half_width": (0.08, 0.12), "body_clearance": (0.04, 0.06),
              "body_half_length": (0.15, 0.25), "body_half_height": (0.03, 0.05),
              "body_mass": (1.5, 2.5)}


def _manta_xacro(params: dict, folder) -> str:
    """The manta xacro rendered by xacro with ``params`` (SI): a copy of urdf/ whose
    fin_parameters.xacro holds them and whose fin_inertials.xacro holds their inertials (the
    manta xacro takes no design args, so its defaults are what changes)."""
    import re

    import xacro

    from fin_kinematics.description.inertials import write_inertials_xacro
    from fin_kinematics.paths import URDF_DIR
    for f in URDF_DIR.glob("*.xacro"):
        shutil.copy(f, folder / f.name)
    text = (folder / "fin_parameters.xacro").read_text()
    for name, value in params.items():
        text, n = re.subn(rf'(<xacro:property name="fin_{name}" value=")[^"]*(")',
                          rf"\g<1>{float(value)!r}\g<2>", text)
        assert n == 1, name
    (folder / "fin_parameters.xacro").write_text(text)
    write_inertials_xacro(resolve_parameters(params), folder / "fin_inertials.xacro")
    return xacro.process_file(str(folder / "manta.urdf.xacro")).toprettyxml(indent="  ")


def _within_1e9(a, b):
    """Every joint placement, frame placement and inertia of ``a`` and ``b`` within 1e-9."""
    for j in range(a.njoints):
        assert np.abs(a.jointPlacements[j].homogeneous - b.jointPlacements[j].homogeneous).max() \
            <= 1e-9, a.names[j]
        ia, ib = a.inertias[j], b.inertias[j]
        assert abs(ia.mass - ib.mass) <= 1e-9, a.names[j]
        assert np.abs(ia.lever - ib.lever).max() <= 1e-9, a.names[j]
        assert np.abs(ia.inertia - ib.inertia).max() <= 1e-9, a.names[j]
    for fa, fb in zip(a.frames, b.frames):
        assert np.abs(fa.placement.homogeneous - fb.placement.homogeneous).max() <= 1e-9, fa.name
        assert abs(fa.inertia.mass - fb.inertia.mass) <= 1e-9, fa.name


def _same_robot(direct: fk.Robot, other: fk.Robot):
    """Joint by joint, placement by placement, inertia by inertia; the fins' loops, hulls and
    answers; and the swimming models."""
    from test_variant import _same_model
    for a, b in ((direct.model, other.model), (direct.left.open_model, other.left.open_model),
                 *zip(direct.swimming_models(), other.swimming_models())):
        _same_model(a, b)
        _within_1e9(a, b)
    for side in ("left", "right"):
        fa, fb = direct.fins[side], other.fins[side]
        assert (fa.ball.body_a, fa.ball.body_b, fa.ball.spin_joint, fa.ball.max_tilt) == \
            (fb.ball.body_a, fb.ball.body_b, fb.ball.spin_joint, fb.ball.max_tilt)
        assert np.array_equal(fa.ball.p_ap, fb.ball.p_ap)
        assert np.array_equal(fa.ball.p_bq, fb.ball.p_bq)
        assert [(x.name, x.lower, x.upper) for x in fa.limits] == \
            [(x.name, x.lower, x.upper) for x in fb.limits]
        assert np.array_equal(fa.body.center, fb.body.center)
        assert np.array_equal(fa.body.half, fb.body.half)
        a = direct.solve((0.3, -0.2, 0.1), check_limits=False)
        b = other.solve((0.3, -0.2, 0.1), check_limits=False)
        assert np.abs(a.q - b.q).max() <= 1e-12
        assert fa.body_clearance(0.3, 0.1) == pytest.approx(fb.body_clearance(0.3, 0.1),
                                                            abs=1e-12)


def test_the_default_parameters_give_the_packaged_robot(robot):
    _same_robot(fk.Robot.from_parameters(), robot)


def test_a_robot_from_parameters_equals_the_rendered_manta_xacro(tmp_path):
    from test_variant import DRAW
    rng = np.random.default_rng(5)
    draw = {**DRAW, **ROBOT_DRAW}
    for n in range(2):
        values = {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in draw.items()}
        folder = tmp_path / f"v{n}"
        folder.mkdir()
        other = fk.Robot(_manta_xacro(values, folder))
        direct = fk.Robot.from_parameters(values)
        _same_robot(direct, other)
        # and not the default robot: the check sees a change
        assert abs(direct.model.inertias[0].mass - fk.load_robot().model.inertias[0].mass) > 1e-3


def test_a_robot_from_parameters_pickles_as_its_parameters():
    import pickle
    robot = fk.Robot.from_parameters({"L1": 0.11})
    again = pickle.loads(pickle.dumps(robot))
    assert again.params == robot.params
    _within_1e9(again.model, robot.model)
    fin = pickle.loads(pickle.dumps(robot.right))
    assert fin.model.njoints == robot.model.njoints and fin.prefix == "right_"
    with pytest.raises(fk.FinError, match="no URDF text"):
        robot.urdf_xml
