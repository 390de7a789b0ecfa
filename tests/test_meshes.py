"""The generated meshes and inertials: closed, plausible, physical, mirrored, and not stale."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from trimesh.triangles import mass_properties

from fin_kinematics.description.inertials import (combine, link_inertials,
                                                  render_inertials_xacro)
from fin_kinematics.description.meshes import (LINKS, build_parts, link_mesh, mirror,
                                               write_meshes)
from fin_kinematics.description.parameters import resolve_parameters
from fin_kinematics.errors import FinValueError
from fin_kinematics.paths import INERTIALS_PATH, MESH_DIR


@pytest.fixture(scope="module")
def params():
    return resolve_parameters()


@pytest.fixture(scope="module")
def parts(params):
    return build_parts(params)


@pytest.fixture(scope="module")
def inertials(params):
    return link_inertials(params)


def test_every_link_is_a_closed_volume(parts):
    assert tuple(parts) == LINKS
    for link, link_parts in parts.items():
        for part in link_parts:
            assert part.mesh.is_watertight and part.mesh.volume > 0.0, (link, part.name)
        mesh = link_mesh(link_parts)
        assert mesh.is_watertight and mesh.is_winding_consistent, link
        assert mesh.volume > 0.0, link
        assert np.isclose(mesh.volume, sum(p.mesh.volume for p in link_parts), rtol=1e-12)


def test_masses_are_plausible(parts, inertials):
    for link, inertial in inertials.items():
        print(f"{link:17s} {1e3 * inertial.mass:7.2f} g")
    servos = [p for p in parts["fin_base"] if p.name.startswith("servo")]
    assert len(servos) == 2
    for servo in servos:
        assert 0.050 < servo.mesh.volume * servo.density < 0.070
    total = sum(i.mass for i in inertials.values())
    print(f"{'total':17s} {1e3 * total:7.2f} g")
    assert 0.1 < total < 0.5
    assert all(i.mass > 1e-3 for i in inertials.values())  # every body has mass (MuJoCo)


def test_inertias_are_physical(inertials):
    for link, inertial in inertials.items():
        inertia = inertial.inertia
        assert np.array_equal(inertia, inertia.T), link
        principal = np.linalg.eigvalsh(inertia)
        assert principal[0] > 0.0, link
        a, b, c = principal
        assert a + b >= c * (1.0 - 1e-9), link  # thin plates reach equality
        assert inertial.com.shape == (3,)


def test_combine_matches_a_single_body(parts, params):
    # one material: the parallel-axis sum over parts equals trimesh on the whole link mesh
    link_parts = parts["connector"]
    density = params["steel_density"]
    assert {p.density for p in link_parts} == {density}
    props = [mass_properties(p.mesh.triangles, density=density) for p in link_parts]
    combined = combine([p.mass for p in props], [p.center_mass for p in props],
                       [p.inertia for p in props])
    whole = mass_properties(link_mesh(link_parts).triangles, density=density)
    assert np.isclose(combined.mass, whole.mass, rtol=1e-12)
    assert np.allclose(combined.com, whole.center_mass, rtol=0.0, atol=1e-12)
    assert np.allclose(combined.inertia, whole.inertia, rtol=1e-9, atol=1e-15)


def test_mirror_flips_y_and_keeps_the_volume(parts):
    for link, link_parts in parts.items():
        mesh = link_mesh(link_parts)
        mirrored = mirror(mesh)
        assert mirrored.is_watertight, link
        assert np.isclose(mirrored.volume, mesh.volume, rtol=1e-12), link
        assert np.allclose(mirrored.bounds[:, 1], -mesh.bounds[::-1, 1]), link
        assert np.allclose(mirrored.bounds[:, [0, 2]], mesh.bounds[:, [0, 2]]), link


def test_two_material_link_mass_is_the_sum_of_its_parts(parts, inertials, params):
    link_parts = parts["compliant_3"]
    assert {p.density for p in link_parts} == {params["petg_density"], params["carbon_density"]}
    expected = sum(p.mesh.volume * p.density for p in link_parts)
    assert np.isclose(inertials["compliant_3"].mass, expected, rtol=1e-12)


def test_lateral_link_is_a_naca0022(parts, params):
    mesh = link_mesh(parts["lateral_link"])
    section = mesh.section(plane_origin=[0.0, params["L1"] / 2, 0.0], plane_normal=[0.0, 1.0, 0.0])
    extent = section.bounds[1] - section.bounds[0]
    assert np.isclose(extent[0], params["lateral_chord"], rtol=1e-6)
    assert extent[2] / extent[0] == pytest.approx(0.22, rel=2e-3)


def test_committed_files_are_not_stale(tmp_path, params, inertials):
    written = write_meshes(params, tmp_path)
    assert len(written) == 2 * len(LINKS)
    for path in written:
        committed = MESH_DIR / path.relative_to(tmp_path)
        assert committed.read_bytes() == path.read_bytes(), (
            f"{committed} is stale: run python -m fin_kinematics.description.generate")
    for side in ("left", "right"):
        loaded = trimesh.load(MESH_DIR / side / "compliant_3.stl")
        assert loaded.is_watertight and loaded.volume > 0.0
    assert INERTIALS_PATH.read_text(encoding="utf-8") == render_inertials_xacro(inertials), (
        f"{INERTIALS_PATH} is stale: run python -m fin_kinematics.description.generate")


def test_writing_is_deterministic(tmp_path, params):
    first = [p.read_bytes() for p in write_meshes(params, tmp_path / "a")]
    second = [p.read_bytes() for p in write_meshes(params, tmp_path / "b")]
    assert first == second
    assert all(b[:80] == bytes(80) for b in first)  # no timestamp or name in the STL header


def test_inconsistent_shape_parameters_are_refused(params):
    with pytest.raises(FinValueError, match="rod_diameter"):
        build_parts(resolve_parameters({"rod_diameter": params["sleeve_diameter"]}))
    with pytest.raises(FinValueError, match="hub_length"):
        build_parts(resolve_parameters({"hub_length": 0.0}))
