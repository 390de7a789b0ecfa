"""Mesh paths resolve without ROS in Pinocchio, yourdfpy and MuJoCo."""

import pytest
import yourdfpy

import fin_kinematics as fk
from fin_kinematics.paths import URDF_PATH

LINKS_WITH_MESHES = 10


def test_pinocchio_finds_every_mesh():
    for kind in ("visual", "collision"):
        g = fk.load().geometry_model(kind)
        assert g.ngeoms == LINKS_WITH_MESHES
        for obj in g.geometryObjects:
            assert obj.meshPath.endswith(".stl")


def test_yourdfpy_finds_every_mesh():
    robot = yourdfpy.URDF.load(str(URDF_PATH), load_meshes=True, build_scene_graph=True)
    meshes = [g for g in robot.scene.geometry.values()]
    assert len(meshes) == LINKS_WITH_MESHES
    assert all(m.is_watertight for m in meshes)
    assert robot.validate()


def test_mujoco_loads_the_urdf_and_keeps_the_frames():
    mujoco = pytest.importorskip("mujoco")
    m = mujoco.MjModel.from_xml_path(str(URDF_PATH))
    bodies = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, i) for i in range(m.nbody)}
    assert {"ball_m", "ball_n", "fin_tip", "rear_link", "connector"} <= bodies
    assert m.nmesh == LINKS_WITH_MESHES
    assert m.neq == 2  # psi_2 and psi_3 follow psi_1 as joint equalities
