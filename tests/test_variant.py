"""A fin built straight from its parameters (Fin.from_parameters) equals the fin of the xacro
rendered with the same parameters and their inertials: joint by joint, frame by frame, inertia by
inertia, limits, loop, body clearance, and the answers they give."""

import numpy as np
import pinocchio as pin
import pytest

import fin_kinematics as fk
from fin_kinematics.description.generate import render_variant
from fin_kinematics.description.parameters import RANGES, resolve_parameters
from fin_kinematics.errors import FinValueError
from fin_kinematics.fin import Fin

#: Ranges drawn for the random variants: every xacro arg that shapes the model, and the
#: densities and fill that only change the inertials [SI].
DRAW = {"l0": (0.14, 0.20), "L1": (0.09, 0.13), "L2": (0.16, 0.20), "L5": (0.09, 0.12),
        "H1": (0.025, 0.04), "H2": (0.02, 0.03), "H3": (0.25, 0.36), "tip_chord": (0.08, 0.14),
        "ball_mount_angle": (0.2, 0.8), "theta_max": (1.2, 1.57), "theta_2_max": (1.0, 1.57),
        "dz3_max": (0.03, 0.045), "dz4_max": (0.03, 0.045), "psi_max": (0.5, 0.9),
        "ball_tilt_max": (0.2, 0.3), "asa_fill": (0.3, 1.0), "steel_density": (7000, 8000),
        "carbon_density": (1400, 1800)}


def _variants(n, seed):
    rng = np.random.default_rng(seed)
    return [{k: float(rng.uniform(lo, hi)) for k, (lo, hi) in DRAW.items()} for _ in range(n)]


def _same_model(a: pin.Model, b: pin.Model):
    assert (a.njoints, a.nq, a.nv, len(a.frames)) == (b.njoints, b.nq, b.nv, len(b.frames))
    for j in range(a.njoints):
        assert a.names[j] == b.names[j] and a.parents[j] == b.parents[j]
        assert a.joints[j].shortname() == b.joints[j].shortname(), a.names[j]
        pa, pb = a.jointPlacements[j], b.jointPlacements[j]
        assert np.allclose(pa.translation, pb.translation, rtol=0, atol=1e-15), a.names[j]
        assert np.allclose(pa.rotation, pb.rotation, rtol=0, atol=1e-15), a.names[j]
        ia, ib = a.inertias[j], b.inertias[j]
        # the xacro's inertials are written with 9 significant digits: 5e-9 relative at worst
        assert ia.mass == pytest.approx(ib.mass, rel=1e-8, abs=0), a.names[j]
        scale = max(np.trace(ib.inertia), 1e-300)
        gyration = np.sqrt(scale / max(ib.mass, 1e-300))
        assert np.abs(ia.lever - ib.lever).max() <= 1e-8 * gyration, a.names[j]
        assert np.abs(ia.inertia - ib.inertia).max() <= 1e-8 * scale, a.names[j]
    for fa, fb in zip(a.frames, b.frames):
        assert (fa.name, fa.parentJoint, fa.type) == (fb.name, fb.parentJoint, fb.type)
        assert np.allclose(fa.placement.homogeneous, fb.placement.homogeneous, rtol=0,
                           atol=1e-15), fa.name
        assert fa.inertia.mass == pytest.approx(fb.inertia.mass, rel=1e-8, abs=0), fa.name
    for attr in ("lowerPositionLimit", "upperPositionLimit", "effortLimit", "velocityLimit"):
        assert np.array_equal(getattr(a, attr), getattr(b, attr)), attr
    for j in range(1, a.njoints):  # the axes, from each joint's motion subspace at rest
        da, db = a.joints[j].createData(), b.joints[j].createData()
        q = pin.neutral(a)
        a.joints[j].calc(da, q)
        b.joints[j].calc(db, q)
        assert np.array_equal(np.array(da.S), np.array(db.S)), a.names[j]


@pytest.mark.parametrize("side, prefix, seed", [("left", "", 1), ("right", "r_", 2)])
def test_direct_build_equals_the_xacro_render(side, prefix, seed):
    for values in _variants(3 if side == "left" else 1, seed):
        direct = Fin.from_parameters(values, prefix=prefix, side=side)
        text = render_variant(resolve_parameters(values), {"prefix": prefix, "side": side})
        xacro = Fin(text, prefix=prefix)
        _same_model(direct.model, xacro.model)
        _same_model(direct.open_model, xacro.open_model)
        assert direct.ball.body_a == xacro.ball.body_a and direct.ball.body_b == xacro.ball.body_b
        assert np.array_equal(direct.ball.p_ap, xacro.ball.p_ap)
        assert np.array_equal(direct.ball.p_bq, xacro.ball.p_bq)
        assert direct.ball.max_tilt == xacro.ball.max_tilt
        assert direct.ball.spin_joint == xacro.ball.spin_joint
        assert [(lim.name, lim.lower, lim.upper) for lim in direct.limits] == \
            [(lim.name, lim.lower, lim.upper) for lim in xacro.limits]
        assert np.allclose(direct.body.local_points, xacro.body.local_points, rtol=0, atol=1e-15)
        assert np.array_equal(direct.body.center, xacro.body.center)
        assert np.array_equal(direct.body.half, xacro.body.half)
        assert direct.closure.predictor == xacro.closure.predictor
        # and the answers: a closed loop with its limits, the body clearance
        for t1, t5, psi in ((0.3, -0.2, 0.1), (-0.5, 0.1, -0.3)):
            a = direct.solve(t1, t5, psi, check_limits=False)
            b = xacro.solve(t1, t5, psi, check_limits=False)
            assert (a.theta_2, a.dz_3, a.dz_4) == pytest.approx((b.theta_2, b.dz_3, b.dz_4),
                                                                abs=1e-12)
            assert a.tip == pytest.approx(b.tip, abs=1e-12)
            assert direct.body_clearance(t1, psi) == pytest.approx(
                xacro.body_clearance(t1, psi), abs=1e-12)


def test_direct_build_gives_the_xacro_dynamics():
    """The inverse dynamics with water of the two builds agree to the inertials' 9 digits."""
    from fin_kinematics.dynamics.cycles import cpg_cycles
    from fin_kinematics.dynamics.inverse_dynamics import FinDynamics
    from fin_kinematics.dynamics.power import power_report
    from fin_kinematics.trajectory import solve_trajectory

    values = _variants(1, 5)[0]
    direct = Fin.from_parameters(values)
    xacro = Fin(render_variant(resolve_parameters(values)))
    motion = cpg_cycles(samples_per_cycle=48)
    reps = [power_report(FinDynamics(f, params=resolve_parameters(values)),
                         solve_trajectory(f, motion, 0.5, check_limits=False))
            for f in (direct, xacro)]
    assert reps[0].P_plus == pytest.approx(reps[1].P_plus, rel=1e-7)
    assert reps[0].water_force_mean == pytest.approx(reps[1].water_force_mean, rel=1e-7)
    for n in ("theta_1", "theta_5", "psi"):
        assert reps[0].servos[n].torque_peak == pytest.approx(reps[1].servos[n].torque_peak,
                                                              rel=1e-7)


def test_the_default_parameters_give_the_packaged_fin():
    _same_model(Fin.from_parameters().model, fk.load().model)


def test_bad_parameters_are_refused_by_name():
    with pytest.raises(FinValueError, match="L1"):
        Fin.from_parameters({"L1": -0.1})
    with pytest.raises(FinValueError, match="unknown fin parameter 'L7'"):
        Fin.from_parameters({"L7": 0.1})
    with pytest.raises(FinValueError, match="side"):
        Fin.from_parameters(side="up")
    assert RANGES["L1"][0] > 0


def test_the_urdf_of_a_direct_fin_is_its_xacro_render():
    values = _variants(1, 9)[0]
    fin = Fin.from_parameters(values)
    assert fin.urdf_xml == render_variant(resolve_parameters(values),
                                          {"prefix": "", "side": "left"})


def test_link_inertials_equal_trimesh_mass_properties():
    """The one-pass divergence-theorem integrals against trimesh's per-part mass properties
    combined by the parallel-axis theorem (an independent path), on a random variant."""
    from trimesh.triangles import mass_properties

    from fin_kinematics.description.inertials import combine, link_inertials
    from fin_kinematics.description.meshes import build_parts

    p = resolve_parameters({**_variants(1, 11)[0], "hub_diameter": 0.018, "ball_diameter": 0.011})
    fast = link_inertials(p)
    for link, parts in build_parts(p).items():
        props = [mass_properties(part.mesh.triangles, density=part.density) for part in parts]
        ref = combine([x.mass for x in props], [x.center_mass for x in props],
                      [x.inertia for x in props])
        scale = np.trace(ref.inertia)
        assert fast[link].mass == pytest.approx(ref.mass, rel=1e-12), link
        assert np.abs(fast[link].com - ref.com).max() <= 1e-12 * np.sqrt(scale / ref.mass)
        assert np.abs(fast[link].inertia - ref.inertia).max() <= 1e-12 * scale, link


def test_scaled_primitives_are_trimesh_bit_for_bit():
    import trimesh

    from fin_kinematics.description.meshes import CYLINDER_SECTIONS, _revolved

    rng = np.random.default_rng(3)
    for r, h, bore in rng.uniform([0.002, 0.005, 0.0005], [0.02, 0.3, 0.0019], (5, 3)):
        v, f = _revolved(r, h, 0.0)
        m = trimesh.creation.cylinder(r, h, sections=CYLINDER_SECTIONS)
        assert np.array_equal(v, m.vertices) and np.array_equal(f, m.faces)
        v, f = _revolved(r, h, bore)
        m = trimesh.creation.annulus(bore, r, h, sections=CYLINDER_SECTIONS)
        assert np.array_equal(v, m.vertices) and np.array_equal(f, m.faces)


def test_section_integrals_equal_the_meshes_divergence_integrals():
    """The parts integrated from their sections (tubes, foil, tip plate: prisms, the mesh
    made only when read) against the divergence-theorem integrals of their own meshes'
    triangles (an independent path), on a fresh random variant; the scalar grid rounding the
    sections use equals the meshes'."""
    from fin_kinematics.description.inertials import volume_integrals
    from fin_kinematics.description.meshes import _on_grid, _on_grid_1, build_parts

    p = resolve_parameters({**_variants(1, 13)[0], "petg_thickness": 0.00093,
                            "tip_chord": 0.1017})
    parts = [part for ps in build_parts(p).values() for part in ps]
    known = [part for part in parts if part.solid.integrals is not None
             or (part.solid.pieces and all(q.integrals is not None for q in part.solid.pieces))]
    names = {part.name for part in known}
    assert {"shaft", "hub", "foil", "sleeve", "rod", "collar", "tip_plate"} <= names, names
    for part in known:
        s = part.solid
        fast = s.integrals if s.pieces is None else np.sum([q.integrals for q in s.pieces], 0)
        mesh = volume_integrals(s.vertices[s.faces])
        scale = np.abs(mesh).max()
        assert np.abs(fast - mesh).max() <= 1e-12 * scale, part.name
        assert fast[0] > 0, part.name
    xs = np.random.default_rng(4).uniform(-0.4, 0.4, 2000)
    halves = (np.arange(-500, 500) + 0.5) * 1e-7  # ties: halves to even, as np.round
    for x in np.concatenate([xs, halves]):
        assert _on_grid_1(float(x)) == _on_grid(x)
