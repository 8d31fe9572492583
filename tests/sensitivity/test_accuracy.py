"""The accuracy budget (issue 32, item 5) against Monte Carlo of the EXACT kinematics.

The reference is the 2PUS-2PRS's inverse kinematics written out here (never used by the
library; docs/guide/reference_mechanism.md): ``B_i = p + R(rx, ry, 0) a'_i``,
``a'_i = ra (cos phi_i, sin phi_i, 0)``, ``A_i = rb (cos phi_i, sin phi_i, 0)``,
``q_i = B_iz - sqrt(l^2 - |B_i,xy - A_i,xy|^2)``, ``p = (0, y, z)``, whose forward kinematics
is solved by Newton, batched over samples that each have their own design ``(ra, rb, l)`` and
actuators. The budget itself is computed on the URDF path (pm_dhj.load("2pus-2prs")).
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

import pm_dhj
from pm_dhj.core.errors import InputError, ModelError
from pm_dhj.core.rotations import euler_xyz_to_matrix
from pm_dhj.differentiation.budget import accuracy, zonotope_radius
from pm_dhj.engines.analytic.pm_2pus_2prs import Pm2PUS2PRS

PHI = np.arange(4) * np.pi / 2
RING = np.stack([np.cos(PHI), np.sin(PHI), np.zeros(4)], axis=-1)  # (4, 3)
PAPER = np.array([Pm2PUS2PRS.ra, Pm2PUS2PRS.rb, Pm2PUS2PRS.l])
POSES = np.array([
    [0, 0.01, 0.14, 0.05, 0.05, 0],
    [0, 0.03, 0.15, 0.12, -0.08, 0],
    [0, -0.02, 0.16, -0.1, 0.06, 0],
    [0, 0.01, 0.12, 0.35, 0.3, 0],
    [0, -0.04, 0.19, -0.4, -0.5, 0],
])
RESOLUTION, TOLERANCE = "1um", "ra=0.05mm,rb=0.05mm,l=0.1mm"
HALF = np.array([1e-6] * 4 + [5e-5, 5e-5, 1e-4])  # slider_1..4, ra, rb, l (m)
RMS_TOL = 0.03
SMALL = 0.01


def _points(u, ra):
    rot = euler_xyz_to_matrix(u[:, 2], u[:, 3], 0.0)
    centre = np.stack([np.zeros(len(u)), u[:, 0], u[:, 1]], axis=-1)
    return centre[:, None] + np.einsum("sij,kj->ski", rot, RING) * ra[:, None, None]


def exact_inverse(u, ra, rb, l):
    """Slider positions (S, 4) at ``u = (y, z, rx, ry)`` (S, 4), designs (S,) each."""
    b = _points(u, ra)
    base = RING[None] * rb[:, None, None]
    horizontal = np.sum((b[..., :2] - base[..., :2]) ** 2, axis=-1)
    return b[..., 2] - np.sqrt(l[:, None] ** 2 - horizontal)


def exact_forward(q, u0, ra, rb, l):
    """``(y, z, rx, ry)`` (S, 4) with ``exact_inverse(u) = q``, solved from ``u0`` by the chord
    method (Newton with the Jacobian of the first sample at ``u0``: the samples are 1e-4 away,
    so each step divides the error by ~1e3), to a residual of 1e-15 m."""
    u = np.array(u0, float)
    h = 1e-6
    jac = np.empty((4, 4))
    for k in range(4):
        du = np.zeros(4)
        du[k] = h
        one = [v[:1] for v in (ra, rb, l)]
        jac[:, k] = (exact_inverse(u[:1] + du, *one) - exact_inverse(u[:1] - du, *one))[0] / (
            2 * h)
    inverse = np.linalg.inv(jac)
    for _ in range(40):
        r = exact_inverse(u, ra, rb, l) - q
        if np.abs(r).max() < 1e-15:
            return u
        u = u - r @ inverse.T
    raise AssertionError(f"no convergence: residual {np.abs(r).max():.3g}")


def displacements(pose, errors):
    """Exact displacements of the pose coordinates (S, 6) and of the points (S, 4, 3) for
    errors (S, 7) = (slider_1..4, ra, rb, l) in m."""
    s = len(errors)
    u0 = np.tile(pose[[1, 2, 3, 4]], (s, 1))
    nominal = np.tile(PAPER, (s, 1))
    q0 = exact_inverse(u0, *nominal.T)
    design = nominal + errors[:, 4:]
    u = exact_forward(q0 + errors[:, :4], u0, *design.T)
    d_pose = np.zeros((s, 6))
    d_pose[:, [1, 2, 3, 4]] = u - u0
    d_points = _points(u, design[:, 0]) - _points(u0, nominal[:, 0])
    return d_pose, d_points


def test_the_reference_is_the_closed_form():
    """The written-out inverse kinematics is the library's (at the paper's design)."""
    u = POSES[:, [1, 2, 3, 4]]
    q = exact_inverse(u, *np.tile(PAPER, (len(u), 1)).T)
    np.testing.assert_allclose(q, pm_dhj.evaluate(Pm2PUS2PRS(), POSES).state.q, rtol=1e-12)


@pytest.fixture(scope="module")
def budget():
    return accuracy(pm_dhj.load("2pus-2prs"), grid=POSES, resolution=RESOLUTION,
                    tolerance=TOLERANCE)


def test_monte_carlo_of_the_exact_kinematics(budget):
    """10^4 samples at 5 poses: RMS within 3 % (every component and every point's norm), no
    sample beyond the worst case (up to a second-order excess of 1e-3 of it)."""
    assert budget.sources == ("slider_1", "slider_2", "slider_3", "slider_4", "ra", "rb", "l")
    np.testing.assert_allclose(budget.half_widths, HALF, rtol=1e-12)
    rng = np.random.default_rng(32)
    for i, pose in enumerate(POSES):
        errors = rng.uniform(-1.0, 1.0, (10_000, 7)) * HALF
        d_pose, d_points = displacements(pose, errors)
        for exact, rms, worst in (
            (d_pose, budget.pose_rms[i], budget.pose_worst[i]),
            (d_points, budget.point_rms[i], budget.point_worst[i]),
        ):
            big = rms > 1e-6 * rms.max()
            mc = np.sqrt(np.mean(exact**2, axis=0))
            assert np.all(np.abs(mc[big] / rms[big] - 1) < RMS_TOL), (i, mc / rms)
            assert np.all(np.abs(exact).max(axis=0) <= worst * (1 + 1e-3) + 1e-12 * rms.max())
        norms = np.linalg.norm(d_points, axis=-1)
        mc = np.sqrt(np.mean(norms**2, axis=0))
        assert np.all(np.abs(mc / budget.point_rms_norm[i] - 1) < RMS_TOL)
        assert np.all(norms.max(axis=0) <= budget.point_worst_norm[i] * (1 + 1e-3))


def test_the_worst_case_is_attained_at_its_vertex(budget):
    """The exact displacement at the sign vertex of each component's worst case equals that
    worst case to first order (errors scaled by 0.01: the second-order part, 3e-3 of it at
    full size near a singularity, shrinks 100 times): the bound is tight, not merely safe."""
    for i, pose in enumerate(POSES):
        jac = budget.point_jacobian[i]  # (4, 3, 7)
        for k, c in ((0, 2), (1, 1), (3, 0)):
            if budget.point_worst[i, k, c] < 1e-9:
                continue
            errors = (np.sign(jac[k, c]) * HALF)[None] * SMALL
            _, d_points = displacements(pose, errors)
            assert abs(d_points[0, k, c] / (SMALL * budget.point_worst[i, k, c]) - 1) < 1e-4
        for c in (1, 2, 3, 4):
            errors = (np.sign(budget.pose_jacobian[i, c]) * HALF)[None] * SMALL
            d_pose, _ = displacements(pose, errors)
            assert abs(d_pose[0, c] / (SMALL * budget.pose_worst[i, c]) - 1) < 1e-4


def test_same_physical_budget_in_m_and_mm(budget):
    mm = accuracy(pm_dhj.load("2pus-2prs", length_unit="mm"), grid=POSES * [1, 1e3, 1e3, 1, 1, 1],
                  resolution=RESOLUTION, tolerance=TOLERANCE)
    assert mm.unit == "mm" and budget.unit == "m"
    np.testing.assert_allclose(mm.half_widths, HALF * 1e3, rtol=1e-12)
    for name in ("point_worst", "point_rms", "point_worst_norm", "point_rms_norm"):
        want = 1e3 * getattr(budget, name)
        np.testing.assert_allclose(getattr(mm, name), want, rtol=1e-7, atol=1e-12 * want.max())
    lengths = np.array([1e3] * 3 + [1.0] * 3)
    np.testing.assert_allclose(mm.pose_worst, budget.pose_worst * lengths, rtol=1e-7,
                               atol=1e-12 * mm.pose_worst.max())
    np.testing.assert_allclose(mm.pose_rms, budget.pose_rms * lengths, rtol=1e-7,
                               atol=1e-12 * mm.pose_rms.max())
    assert mm.worst_pose() == budget.worst_pose()
    assert mm.dominant(mm.worst_pose())["source"] == budget.dominant(budget.worst_pose())["source"]


def test_closed_form_resolution_equals_the_urdf_path(budget):
    """A closed form has J_a in closed form: its actuator budget is the URDF path's; a design
    tolerance on it is refused."""
    cf = accuracy(Pm2PUS2PRS(), grid=POSES, resolution=RESOLUTION)
    assert cf.sources == ("q1", "q2", "q3", "q4")
    np.testing.assert_allclose(cf.point_jacobian, budget.point_jacobian[..., :4], rtol=1e-6,
                               atol=1e-9)
    np.testing.assert_allclose(cf.pose_jacobian, budget.pose_jacobian[..., :4], rtol=1e-6,
                               atol=1e-9)
    with pytest.raises(ModelError, match="tolerance: design tolerances"):
        accuracy(Pm2PUS2PRS(), pose=POSES[1], resolution="1um", tolerance="ra=0.05mm")


def test_joint_origin_tolerance_against_the_regenerated_urdf():
    """A ``JOINT.xyz[k]`` / ``JOINT.rpy[k]`` column at fixed actuators equals the central
    difference of the forward closure of the URDF with that origin moved."""
    from pm_dhj.kinematics.closure import close_at_actuators
    from tests.sensitivity.fd import five_point, with_origin

    model = pm_dhj.load("2pus-2prs")
    urdf = Path(model.source)
    pose = POSES[1]
    b = accuracy(model, pose=pose, tolerance="slider_1.xyz[0]=0.05mm,r_2.rpy[1]=0.01deg")
    ev = pm_dhj.evaluate(model, pose[None])
    for j, (joint, part, k, h) in enumerate((("slider_1", "xyz", 0, 1e-4),
                                              ("r_2", "rpy", 1, 1e-4))):
        def pose_at(d, joint=joint, part=part, k=k):
            moved = with_origin(urdf, joint, part, k, d, "m")
            return {"pose": close_at_actuators(moved, ev.state.q[0],
                                               ev.state.configurations[0])[1]}

        fd = five_point(pose_at, h)["pose"]
        scale = np.abs(fd).max()
        np.testing.assert_allclose(b.pose_jacobian[0, :, j], fd, atol=1e-5 * scale)


def test_selection_rows(budget):
    """With ``selection=``: the actuators' row columns are J_dh = S V_p J_a (the evaluation's),
    and a row that selects one point's component has that component's budget."""
    selection = "y@(1,3); z@1; z@2; z@3"
    b = accuracy(pm_dhj.load("2pus-2prs"), grid=POSES, resolution=RESOLUTION,
                 tolerance=TOLERANCE, selection=selection)
    assert b.rows == ("y@(1,3)", "z@1", "z@2", "z@3")
    jdh = pm_dhj.evaluate(pm_dhj.load("2pus-2prs"), POSES, selection).Jdh
    np.testing.assert_allclose(b.row_jacobian[..., :4], jdh, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(b.row_worst[:, 1], budget.point_worst[:, 0, 2], rtol=1e-12)
    np.testing.assert_allclose(b.row_rms[:, 3], budget.point_rms[:, 2, 2], rtol=1e-12)
    assert b.summary()["worst_pose"]["rows"]["z@2"]["worst"] == b.row_worst[b.worst_pose(), 2]
    # a selection whose J_dh is singular (a repeated row) needs no J_dh: the budget is J_a's
    repeated = accuracy(pm_dhj.load("2pus-2prs"), grid=POSES, resolution=RESOLUTION,
                        tolerance=TOLERANCE, selection="z@1; z@1; z@2; z@3")
    assert (repeated.status == "ok").all()
    np.testing.assert_allclose(repeated.row_worst[:, 0], repeated.row_worst[:, 1], rtol=1e-12)
    np.testing.assert_allclose(repeated.point_worst_norm, budget.point_worst_norm, rtol=1e-12)


def test_revolute_actuators_and_per_actuator_values():
    """An angle applies to revolute actuators (rad); a list gives one value per actuator, and
    NAME=VALUE only the actuators named; the columns are J_a's."""
    model = pm_dhj.load("2rus-2rrs")
    pose = [0, 0.02, 0.16, 0.1, -0.05, 0]
    ja = pm_dhj.evaluate(model, np.array(pose)[None]).Ja[0]
    one = accuracy(model, pose=pose, resolution="0.01deg")
    np.testing.assert_allclose(one.half_widths, np.radians(0.01), rtol=1e-12)
    np.testing.assert_allclose(one.pose_jacobian[0, :3], ja[:3], rtol=1e-12, atol=1e-15)
    listed = accuracy(model, pose=pose, resolution="0.01deg,0.02deg,1e-4,0.01deg")
    np.testing.assert_allclose(listed.half_widths, [np.radians(0.01), np.radians(0.02), 1e-4,
                                                    np.radians(0.01)], rtol=1e-12)
    named = accuracy(model, pose=pose, resolution={model.actuated[2]: "0.05deg"})
    assert named.sources == (model.actuated[2],)
    np.testing.assert_allclose(named.pose_worst[0, :3],
                               np.abs(ja[:3, 2]) * np.radians(0.05), rtol=1e-12)
    with pytest.raises(InputError, match=r"no value for the revolute actuators \(an angle"):
        accuracy(model, pose=pose, resolution="1um")


def test_zonotope_radius_is_the_largest_vertex():
    rng = np.random.default_rng(7)
    for n in range(1, 7):
        for t in range(12):
            g = rng.normal(size=(3, n))
            if t % 3 == 0:
                g[2] = 0.0  # a flat zonotope
            if t % 4 == 0 and n > 1:
                g[:, 1] = -2 * g[:, 0]  # parallel generators
            brute = max(np.linalg.norm(g @ np.array(s))
                        for s in itertools.product((1.0, -1.0), repeat=n))
            assert abs(zonotope_radius(g[None])[0] / brute - 1) < 1e-12


def test_record_is_read_only_and_summarised(budget):
    with pytest.raises(ValueError):
        budget.point_worst[0, 0, 0] = 1.0
    summary = budget.summary()
    i = budget.worst_pose()
    assert summary["worst_pose"]["index"] == i
    assert np.isclose(summary["worst_pose"]["worst"], np.nanmax(budget.worst))
    dominant = budget.dominant(i)
    assert dominant["term"] == max(dominant["terms"].values())


def test_a_singular_pose_has_no_budget():
    """The home of the 2PUS-2PRS is singular (cond(J_dh) infinite): NaN and its status."""
    b = accuracy(pm_dhj.load("2pus-2prs"), grid=[[0, 0, 0.15, 0, 0, 0], POSES[1]],
                 resolution="1um")
    assert list(b.status) == ["singular", "ok"]
    assert np.isnan(b.point_worst[0]).all() and np.isfinite(b.point_worst[1]).all()
    assert b.worst_pose() == 1


def test_a_tolerance_the_loops_cannot_absorb_is_refused():
    """Tilting a planar 3-RRR's revolute axis out of the plane: the loops do not close to first
    order, at any pose: a ModelError naming the parameter and the pose, never a number."""
    model = pm_dhj.load("3-rrr")
    with pytest.raises(ModelError, match=r"tolerance 'c_1.rpy\[1\]': the loops do not absorb "
                                         r"this change at pose 0 \("):
        accuracy(model, grid=[model.home_pose] * 2, resolution="0.01deg",
                 tolerance="c_1.rpy[1]=0.01deg")
    ok = accuracy(model, pose=model.home_pose, resolution="0.01deg",
                  tolerance="c_1.rpy[2]=0.01deg")  # in the plane: absorbed
    assert ok.status[0] == "ok" and np.isfinite(ok.point_worst_norm).all()


@pytest.mark.parametrize("kwargs, match", [
    ({"resolution": "1um", "grid": POSES[:2]}, "give pose= .* or grid="),
    ({}, "give resolution="),
    ({"resolution": "0.01deg"}, "no value for the prismatic actuators"),
    ({"resolution": "1um,2um"}, "two length values"),
    ({"resolution": "slider_9=1um"}, r"\['slider_9'\] are no actuated joints"),
    ({"resolution": "1uf"}, "unit 'uf' is not a length unit"),
    ({"resolution": "-1um"}, "half-width >= 0"),
    ({"resolution": "1um", "tolerance": "ra"}, "write NAME=VALUE"),
    ({"resolution": "1um", "tolerance": "slider_1=1um"}, "is an actuated joint"),
    ({"resolution": "1um", "tolerance": "zz=1mm"}, "'zz' is no design parameter"),
    ({"resolution": "1um", "tolerance": "rev_9.xyz[0]=1mm"},
     "tolerance= \\('rev_9.xyz\\[0\\]'\\): 'rev_9' is no movable joint"),
    ({"resolution": "1um", "tolerance": "r_2.rpy[0]=1mm"}, "not an angle unit"),
])
def test_bad_input_is_named(kwargs, match):
    kwargs = {"pose": POSES[1], **kwargs}
    if "grid" in kwargs:
        kwargs["pose"] = POSES[1]
    with pytest.raises(InputError, match=match):
        accuracy(pm_dhj.load("2pus-2prs"), **kwargs)
