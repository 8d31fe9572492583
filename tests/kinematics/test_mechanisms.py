"""Every bundled mechanism: generated URDF, generic vs analytic vs finite differences, and the
DHJ formulations' unit invariance asserted both ways."""

import numpy as np
import pytest

from pm_dhj import compile_selection, evaluate
from pm_dhj.core.conventions import euler_rate_matrix, euler_xyz_to_matrix
from pm_dhj.core.spatial import point_velocity_matrix
from pm_dhj.kinematics.batched import close_at_pose
from pm_dhj.kinematics.closure import close_at_actuators
from pm_dhj.model import MECHANISMS, load
from pm_dhj.study.formulations import FORMULATIONS, char_length_matrix, compare, projection_matrix
from tests.helpers import assert_text_close, rodrigues

NAMES = list(MECHANISMS)
MM = np.array([1e3, 1e3, 1e3, 1, 1, 1])


def random_poses(name, rng, n):
    """Poses around each mechanism's home: its independent coordinates varied."""
    model = MECHANISMS[name].closed_form()
    poses = np.tile(model.home_pose, (n, 1))
    spans = {"x": 0.03, "y": 0.03, "z": 0.04, "rx": 0.35, "ry": 0.35, "rz": 0.3}
    for k in model.motion.independent:
        name_k = ("x", "y", "z", "rx", "ry", "rz")[k]
        poses[:, k] += rng.uniform(-spans[name_k], spans[name_k], n)
    if name.startswith("2"):
        poses[:, 1] = np.abs(poses[:, 1]) + 0.005  # stay off the y = rx = 0 singular line
    return poses


@pytest.fixture(scope="module", params=NAMES)
def mechanism(request):
    name = request.param
    return (
        name,
        MECHANISMS[name].closed_form(),
        load(MECHANISMS[name].urdf),
        load(MECHANISMS[name].urdf, "mm"),
    )


def test_committed_urdf_equals_generator_and_loads_with_declared_mobility(mechanism):
    name, model, clm, _ = mechanism
    assert_text_close(MECHANISMS[name].generate(), MECHANISMS[name].urdf.read_text())
    assert clm.mobility == clm.motion.dof == model.motion.dof
    assert clm.motion == model.motion and clm.default_selection == model.default_selection


@pytest.mark.parametrize("unit", ["m", "mm"])
def test_generic_equals_analytic(mechanism, unit):
    name, model, clm_m, clm_mm = mechanism
    clm = clm_m if unit == "m" else clm_mm
    scale = 1.0 if unit == "m" else 1e3
    poses = random_poses(name, np.random.default_rng(7), 60) * (MM if unit == "mm" else 1)
    ana = evaluate(model.scaled(scale), poses, model.default_selection)
    gen = evaluate(clm, poses, model.default_selection)
    ok = (ana.status == "ok") & (ana.cond_Jdh < 1e6)
    assert ok.sum() >= 55 and np.all(gen.status[ok] == "ok")
    for key in ("GT", "Ja", "Jdh"):
        a, g = getattr(ana, key)[ok], getattr(gen, key)[ok]
        assert np.max(np.abs(a - g).max(axis=(1, 2)) / np.abs(a).max(axis=(1, 2))) <= 1e-8, key
    for key in ("cond_G", "cond_Jdh"):
        a, g = getattr(ana, key)[ok], getattr(gen, key)[ok]
        assert np.max(np.abs(a - g) / a) <= 1e-8, key
    assert np.allclose(gen.state.pose[ok], ana.state.pose[ok], atol=1e-9 * scale)
    assert np.allclose(gen.state.q[ok], ana.state.q[ok], atol=1e-9 * scale)


def test_actuation_rows_match_finite_differences_of_the_actuator_law(mechanism):
    name, model, _, _ = mechanism
    pose = random_poses(name, np.random.default_rng(8), 1)[0]
    state = model.evaluate(pose[None])
    pose = state.pose[0]
    rot = euler_xyz_to_matrix(*pose[3:])
    local = model.platform_points_local()
    h = 1e-6
    fd = np.zeros((model.n_actuated, 6))
    for k in range(6):
        qs = []
        for sign in (1, -1):
            t = sign * h * np.eye(6)[k]
            b = (pose[:3] + t[:3]) + local @ (rodrigues(t[3:]) @ rot).T
            q = model.actuator_positions(b[None])
            qs.append((q[0] if isinstance(q, tuple) else q)[0])
        fd[:, k] = (qs[0] - qs[1]) / (2 * h)
    gt = state.inverse_jacobian_t[0][: model.n_actuated]
    rows_c = state.inverse_jacobian_t[0][model.n_actuated :]
    # an actuation row may differ from the actuator law's gradient by constraint wrenches only
    # (the Delta's and the 3-UPU's moment parts are made orthogonal to their limbs' couples)
    diff = gt - fd
    if len(rows_c):
        diff = diff - diff @ np.linalg.pinv(rows_c) @ rows_c
    assert np.abs(diff).max() <= 1e-6 * np.abs(gt).max()


@pytest.mark.parametrize(
    "name", [n for n in NAMES if MECHANISMS[n].closed_form().n_actuated < 6]
)  # the 6-UPS has none
def test_constraint_rows_annihilate_feasible_motion(name):
    model = MECHANISMS[name].closed_form()
    pose = random_poses(name, np.random.default_rng(9), 1)[0]
    state = model.evaluate(pose[None])
    h = 1e-6
    for k in model.motion.independent:
        d = h * np.eye(6)[k]
        p_plus, p_minus = (model.evaluate((pose + s * d)[None]).pose[0] for s in (1, -1))
        dp = (p_plus - p_minus) / (2 * h)
        mid = state.pose[0]
        twist = np.r_[dp[:3], euler_rate_matrix(mid[3], mid[4]) @ dp[3:]]
        assert np.abs(state.inverse_jacobian_t[0][model.n_actuated :] @ twist).max() < 1e-7


@pytest.mark.parametrize("unit", ["m", "mm"])
def test_generic_forward_jacobian_matches_forward_closure(mechanism, unit):
    name, _, clm_m, clm_mm = mechanism
    clm = clm_m if unit == "m" else clm_mm
    pose = random_poses(name, np.random.default_rng(10), 1)[0] * (MM if unit == "mm" else 1)
    ev = evaluate(clm, pose[None], clm.default_selection)
    q0, _ = close_at_pose(clm, pose, clm.q_home)
    h = 1e-6
    if clm.n_actuated > clm.motion.dof:  # redundant: actuator rates of the pose's rates
        for k in clm.motion.independent:
            step = h * np.eye(6)[k]
            step = step * (MM if unit == "mm" else 1)
            ends = [close_at_pose(clm, pose + s * step, q0) for s in (1, -1)]
            dq = (ends[0][0] - ends[1][0])[clm.actuated_idx_q] / (2 * h)
            dp = (ends[0][1] - ends[1][1]) / (2 * h)
            mid = ev.state.pose[0]
            twist = np.r_[dp[:3], euler_rate_matrix(mid[3], mid[4]) @ dp[3:]]
            assert np.allclose(ev.GT[0][: clm.n_actuated] @ twist, dq, rtol=1e-5, atol=1e-6)
            assert np.allclose(ev.Ja[0] @ dq, twist, rtol=1e-5, atol=1e-6)
        return
    steps = np.where(clm.length_q[clm.actuated_idx_q], h * MM[0] if unit == "mm" else h, h)
    for k in range(clm.n_actuated):
        step = steps[k] * np.eye(clm.n_actuated)[k]
        ends = [close_at_actuators(clm, ev.state.q[0] + s * step, q0)[1] for s in (1, -1)]
        dp = (ends[0] - ends[1]) / (2 * steps[k])
        mid = ev.state.pose[0]
        twist = np.r_[dp[:3], euler_rate_matrix(mid[3], mid[4]) @ dp[3:]]
        assert np.allclose(ev.Ja[0][:, k], twist, rtol=1e-5, atol=1e-6 * np.abs(ev.Ja[0]).max())


def test_3prs_usual_selection_is_the_single_component_case():
    model = MECHANISMS["3-prs"].closed_form()
    poses = random_poses("3-prs", np.random.default_rng(11), 10)
    ev = evaluate(model, poses, "z@1; z@2; z@3")
    usual = np.zeros((3, 9))
    usual[[0, 1, 2], [2, 5, 8]] = 1.0  # Nigatu & Kim's 0/1 selection: z of the three S centres
    assert np.array_equal(
        compile_selection("z@1; z@2; z@3", ev.state.points, model.motion).matrix[0], usual
    )
    assert np.allclose(ev.Jdh, (point_velocity_matrix(ev.state.points) @ ev.Ja)[:, [2, 5, 8]])


def test_formulations_unit_invariance_both_ways(mechanism):
    name, model, _, _ = mechanism
    pose = random_poses(name, np.random.default_rng(12), 1)
    ev_m = evaluate(model, pose, model.default_selection)
    ev_mm = evaluate(model.scaled(1e3), pose * MM, model.default_selection)
    c_m, c_mm = compare(ev_m, model.motion, model.ra), compare(ev_mm, model.motion, model.ra * 1e3)
    kinds = {"translation": 0, "rotation": 3}
    for key, spec in FORMULATIONS.items():
        if key in kinds and not any(k // 3 * 3 == kinds[key] for k in model.motion.independent):
            assert np.isnan(c_m[key][0]), key  # no such independent component: not defined
            continue
        assert np.isfinite(c_m[key][0]) and np.isfinite(c_mm[key][0]), key
        same = np.isclose(
            c_m[key][0], c_mm[key][0], rtol=1e-6 if key == "char_length_opt" else 1e-9
        )
        assert same == spec["unit_invariant"], key
    assert c_mm["conventional"][0] / c_m["conventional"][0] > 10
    # A characteristic length kept in metres while the model is in mm breaks the invariance.
    wrong = np.linalg.cond(char_length_matrix(ev_mm.Ja, model.motion, np.array([model.ra]))[0])
    mixed = any(k >= 3 for k in model.motion.independent)  # else no rotation row to scale
    assert np.isclose(wrong, c_m["char_length_geom"][0], rtol=1e-3) != mixed


def test_projection_is_basis_free_and_reduces_to_point_full_without_dependent_motion():
    model = MECHANISMS["2pus-2prs"].closed_form()
    pose = random_poses("2pus-2prs", np.random.default_rng(13), 1)
    ev = evaluate(model, pose, model.default_selection)
    proj = projection_matrix(ev.state.points, model.motion)[0]
    vd = point_velocity_matrix(ev.state.points)[0][:, list(model.motion.dependent)]
    mixed = vd @ np.array([[2.0, 1.0], [-3.0, 0.5]])
    assert np.allclose(proj, np.eye(12) - mixed @ np.linalg.pinv(mixed), atol=1e-12)
    assert np.allclose(proj @ vd, 0, atol=1e-12)
    gs = MECHANISMS["6-ups"].closed_form()
    ev6 = evaluate(gs, random_poses("6-ups", np.random.default_rng(14), 3), gs.default_selection)
    out = compare(ev6, gs.motion, gs.ra)
    assert np.allclose(out["projection"], out["point_full"])


def test_rotary_variant_jdh_has_units_of_length():
    """Case 2: J_dh entries scale with the length unit, its condition number does not."""
    model = MECHANISMS["2rus-2rrs"].closed_form()
    pose = random_poses("2rus-2rrs", np.random.default_rng(15), 1)
    ev_m = evaluate(model, pose, model.default_selection)
    ev_mm = evaluate(model.scaled(1e3), pose * MM, model.default_selection)
    assert np.allclose(ev_mm.Jdh, 1e3 * ev_m.Jdh, rtol=1e-9)
    assert np.isclose(ev_mm.cond_Jdh[0], ev_m.cond_Jdh[0], rtol=1e-9)
    linear = MECHANISMS["2pus-2prs"].closed_form()
    lin_pose = random_poses("2pus-2prs", np.random.default_rng(15), 1)
    lin_m, lin_mm = (
        evaluate(linear.scaled(s), lin_pose * [s, s, s, 1, 1, 1], linear.default_selection)
        for s in (1.0, 1e3)
    )
    assert np.allclose(lin_mm.Jdh, lin_m.Jdh, rtol=1e-9)  # case 1: dimensionless
