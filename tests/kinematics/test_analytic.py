"""The analytic 2PUS-2PRS against finite differences of its own kinematics."""

import re

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import fsolve

from pm_dhj import Pm2PUS2PRS, evaluate
from pm_dhj.core.conventions import euler_rate_matrix, euler_xyz_to_matrix
from pm_dhj.dhj.forward_jacobian import forward_jacobian
from tests.helpers import pose_of, random_poses, rodrigues

SEL = "y@(1,3); z@1; z@2; z@3"


def fd_actuation_rows(model, pose, h=1e-6):
    """dq/d(twist) by central differences along each twist component (pose moved by the twist)."""
    rows = np.zeros((4, 6))
    rot = euler_xyz_to_matrix(*pose[3:])
    for k in range(6):
        twist = np.eye(6)[k]
        qs = []
        for sign in (1, -1):
            p = pose[:3] + sign * h * twist[:3]
            w = sign * h * twist[3:]
            r = rodrigues(w) @ rot
            qs.append(_ik_q_from_position_rotation(model, p, r))
        rows[:, k] = (qs[0] - qs[1]) / (2 * h)
    return rows


def _ik_q_from_position_rotation(model, p, rot):
    """IK without the x = rz = 0 restriction: the actuation law holds for any rigid motion."""
    b = p + model.platform_points_local() @ rot.T
    horizontal = b[:, :2] - model.base_points()[:, :2]
    return b[:, 2] - np.sqrt(model.l**2 - np.sum(horizontal**2, axis=1))


@pytest.mark.parametrize("pose", [pose_of(0.02, 0.15, 0.3, -0.4), pose_of(-0.03, 0.1, -0.6, 0.7)])
def test_actuation_rows_match_finite_differences(model, pose):
    gt = model.evaluate(pose[None]).inverse_jacobian_t[0]
    fd = fd_actuation_rows(model, pose)
    assert np.abs(gt[:4] - fd).max() <= 1e-6 * np.abs(gt[:4]).max()


def feasible_twists(model, pose, h=1e-6):
    """Twists of the 4 independent pose rates (x = rz = 0 kept), by central differences."""
    out = []
    for k in (1, 2, 3, 4):
        d = np.zeros(6)
        d[k] = h
        r_plus, r_minus = (euler_xyz_to_matrix(*(pose + s * d)[3:]) for s in (1, -1))
        w_hat = (r_plus - r_minus) / (2 * h) @ euler_xyz_to_matrix(*pose[3:]).T
        v = np.eye(6)[k][:3]
        out.append(np.r_[v, w_hat[2, 1], w_hat[0, 2], w_hat[1, 0]])
    return np.array(out).T


def test_constraint_rows_annihilate_feasible_twists(model):
    for pose in random_poses(np.random.default_rng(1), 20):
        gt = model.evaluate(pose[None]).inverse_jacobian_t[0]
        twists = feasible_twists(model, pose)
        assert np.abs(gt[4:] @ twists).max() < 1e-8
        # w_z = ry_dot sin(rx) is a real dependent motion: not zero.
        assert np.isclose(twists[5, 3], np.sin(pose[3]), atol=1e-8)


def test_euler_rate_matrix_matches_finite_differences():
    pose = pose_of(0, 0.1, 0.4, -0.7)
    e = euler_rate_matrix(pose[3], pose[4])
    assert np.allclose(e[:, :2], feasible_twists(Pm2PUS2PRS(), pose)[3:, 2:], atol=1e-8)


def forward_kinematics(model, q, guess):
    """Pose (y, z, rx, ry) with IK(pose) = q, solved numerically (independent of J_a)."""

    def residual(u):
        return model.inverse_kinematics(np.array([[0, u[0], u[1], u[2], u[3], 0]])).q[0] - q

    u = fsolve(residual, guess[[1, 2, 3, 4]], xtol=1e-13)
    return np.array([0, u[0], u[1], u[2], u[3], 0])


def test_forward_jacobian_matches_finite_differences_of_forward_kinematics(model):
    pose = pose_of(0.03, 0.15, 0.35, -0.25)
    ja = forward_jacobian(model.evaluate(pose[None]).inverse_jacobian_t, 4)[0]
    q0 = model.inverse_kinematics(pose[None]).q[0]
    h = 1e-6
    for k in range(4):
        dq = np.eye(4)[k] * h
        p_plus, p_minus = (forward_kinematics(model, q0 + s * dq, pose) for s in (1, -1))
        dp = (p_plus - p_minus) / (2 * h)
        twist = np.r_[dp[:3], euler_rate_matrix(pose[3], pose[4]) @ dp[3:]]
        assert np.allclose(ja[:, k], twist, rtol=1e-5, atol=1e-6 * np.abs(ja).max())


def test_forward_jacobian_does_not_depend_on_constraint_basis(model):
    rng = np.random.default_rng(2)
    gt = model.evaluate(random_poses(rng, 10)).inverse_jacobian_t
    mix = rng.normal(size=(10, 2, 2)) + 3 * np.eye(2)
    other = gt.copy()
    other[:, 4:] = mix @ gt[:, 4:]
    assert np.allclose(forward_jacobian(gt, 4), forward_jacobian(other, 4), rtol=1e-9, atol=1e-12)
    assert not np.allclose(np.linalg.cond(gt), np.linalg.cond(other))


def _in_mm(pose):
    return pose * np.array([1000, 1000, 1000, 1, 1, 1])


def test_cond_jdh_is_unit_invariant_and_cond_g_is_not(model):
    poses = random_poses(np.random.default_rng(3), 50)
    ev_m = evaluate(model, poses, SEL)
    ev_mm = evaluate(model.scaled(1000), _in_mm(poses), SEL)
    assert np.all(ev_m.status == "ok")
    assert np.allclose(ev_mm.cond_Jdh, ev_m.cond_Jdh, rtol=1e-9, atol=0)
    assert np.all(ev_mm.cond_G / ev_m.cond_G > 10)


def test_z_changes_no_jacobian(model):
    poses = np.array([pose_of(0.02, z, 0.3, -0.2) for z in (0.1, 0.15, 0.2)])
    ev = evaluate(model, poses, SEL)
    for name in ("GT", "Ja", "Jdh"):
        mats = getattr(ev, name)
        assert np.allclose(mats[0], mats[1:], rtol=1e-12, atol=1e-12), name


def test_type_two_singularity_at_y0_rx0_is_flagged_not_raised(model):
    poses = np.array([pose_of(0.0, z, 0.0, ry) for z in (0.1, 0.2) for ry in (-0.5, 0.0, 0.7)])
    ev = evaluate(model, poses, SEL)
    assert np.all(ev.status == "singular")
    assert np.all(np.isinf(ev.cond_Jdh)) and np.all(ev.lci_Jdh == 0)
    near = evaluate(model, np.array([pose_of(0.0, 0.15, 0.01, 0.2)]), SEL)
    assert near.status[0] == "ok" and np.isfinite(near.cond_Jdh[0])


def test_batch_equals_single_poses(model):
    poses = random_poses(np.random.default_rng(4), 7)
    batch = evaluate(model, poses, SEL)
    for i, pose in enumerate(poses):
        single = evaluate(model, pose[None], SEL)
        assert np.allclose(single.Jdh[0], batch.Jdh[i])


@settings(max_examples=40, deadline=None)
@given(
    ra=st.floats(0.05, 0.4),
    rb_extra=st.floats(0.05, 0.4),
    l_extra=st.floats(0.05, 1.0),
    y=st.floats(-0.05, 0.05),
    rx=st.floats(-0.8, 0.8),
    ry=st.floats(-0.8, 0.8),
    scale=st.sampled_from([1e-3, 1e2, 1e3]),
)
def test_property_unit_invariance_and_fd_rows(ra, rb_extra, l_extra, y, rx, ry, scale):
    model = Pm2PUS2PRS(ra, ra + rb_extra, rb_extra + l_extra + 0.1)
    pose = pose_of(y, 0.1, rx, ry)
    ev = evaluate(model, pose[None], SEL)
    assume(ev.status[0] == "ok" and ev.cond_Jdh[0] <= 1e7)
    scaled = evaluate(model.scaled(scale), (pose * np.r_[[scale] * 3, [1] * 3])[None], SEL)
    assert np.isclose(scaled.cond_Jdh[0], ev.cond_Jdh[0], rtol=1e-7)
    fd = fd_actuation_rows(model, pose)
    assert np.abs(ev.GT[0, :4] - fd).max() <= 1e-5 * np.abs(fd).max()


def test_unreachable_pose_names_the_limb(model):
    ev = evaluate(model, np.array([pose_of(0.6, 0.15, 0, 0)]), SEL)
    assert ev.status[0] == "unreachable"
    assert ev.problems[0].startswith("limb ")
    assert np.isnan(ev.cond_Jdh[0])


def test_dependent_coordinates_must_be_zero(model):
    pose = pose_of(0, 0.15, 0.2, 0.1)
    pose[0] = 0.01
    ev = evaluate(model, pose[None], SEL)
    assert ev.status[0] == "unreachable" and "x and rz are dependent" in ev.problems[0]


def test_bad_pose_arrays_are_typed_errors(model):
    from pm_dhj import InputError

    for bad, needle in [
        (np.zeros((3, 5)), "shape (3, 5)"),
        ([[0, 0, np.nan, 0, 0, 0]], "pose 0 is not finite"),
        ("abc", "not an array of numbers"),
    ]:
        with pytest.raises(InputError, match=re.escape(needle)):
            evaluate(model, bad, SEL)
