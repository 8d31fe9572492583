"""Over-constrained mechanisms on the generic path: a planar 3-RPR (each limb transmits f_z,
m_x, m_y: nine constraint wrenches of rank three) gets G^T with a rank-revealing, smooth basis
of its constraint wrench system, and a J_a that matches finite differences of the closure."""

import numpy as np
import pytest

import pm_dhj
from pm_dhj.kinematics.closure import close_at_actuators
from pm_dhj.kinematics.screws import nominal_constraint_counts
from tests.helpers import DATA

RPR = DATA / "planar" / "pm_3rpr.urdf"
POSE = np.array([0.02, -0.01, 0.0, 0.0, 0.0, np.radians(5)])


@pytest.fixture(scope="module")
def rpr():
    return pm_dhj.load(RPR)


def test_load_time_mobility_equals_the_rank_the_evaluation_uses(rpr):
    counts, reference = nominal_constraint_counts(rpr)
    assert counts == [3, 3, 3] and reference.shape == (6, 3)
    assert rpr.mobility == 6 - reference.shape[1] == rpr.motion.dof == 3


def test_forward_jacobian_matches_finite_differences_of_the_closure(rpr):
    at = pm_dhj.query(rpr, pose=POSE, selection="x@1; y@2; x@3")
    assert at.status == "ok" and at.GT.shape == (6, 6)
    h, columns = 1e-6, []
    for k in range(3):
        step = np.zeros(3)
        step[k] = h
        plus = close_at_actuators(rpr, at.q + step, rpr.q_home)[1]
        minus = close_at_actuators(rpr, at.q - step, rpr.q_home)[1]
        columns.append((plus - minus) / (2 * h))  # rx = ry = 0: angle rates are w
    fd = np.array(columns).T
    assert np.allclose(at.Ja, fd, atol=1e-6 * np.abs(fd).max())


def test_cond_jdh_is_unit_invariant_and_cond_g_is_not(rpr):
    mm = pm_dhj.load(RPR, "mm")
    a = pm_dhj.query(rpr, pose=POSE, selection="x@1; y@2; x@3")
    b = pm_dhj.query(mm, pose=POSE * [1e3, 1e3, 1e3, 1, 1, 1], selection="x@1; y@2; x@3")
    assert np.isclose(a.cond_Jdh, b.cond_Jdh, rtol=1e-9)
    assert not np.isclose(a.cond_G, b.cond_G, rtol=1e-3)


def test_the_constraint_basis_changes_smoothly_along_a_sweep_line(rpr):
    poses = np.zeros((41, 6))
    poses[:, 0] = np.linspace(-0.05, 0.05, 41)
    poses[:, 5] = np.radians(np.linspace(-20, 20, 41))
    ev = pm_dhj.evaluate(rpr, poses, "x@1; y@2; x@3")
    assert np.all(ev.reachable) and (ev.status == "ok").sum() >= 38
    rows = ev.GT[:, 3:]  # the three constraint rows
    jumps = np.abs(np.diff(rows, axis=0)).max(axis=(1, 2))
    assert jumps.max() < 10 * np.median(jumps) + 1e-12  # no sign flip or swap between neighbours
    # and they annihilate every feasible twist: G_c^T J_a = 0
    ok = ev.status == "ok"
    assert np.abs(np.einsum("nij,njk->nik", rows[ok], ev.Ja[ok])).max() < 1e-9


def test_a_change_of_rank_of_the_constraint_system_is_flagged():
    from pm_dhj.kinematics.screws import TwistSystem, inverse_jacobian_from_twists

    rng = np.random.default_rng(5)
    planar = np.zeros((2, 6, 3))  # twists of a planar limb: v_x, v_y, w_z directions
    planar[:, [0, 1, 5], [0, 1, 2]] = 1.0
    planar[1, :, 2] = planar[1, :, 1]  # pose 1: the limb loses a dimension
    other = np.broadcast_to(np.eye(6)[:, [0, 1, 5]], (2, 6, 3)) + 0 * rng.normal(size=(2, 6, 3))
    systems = [TwistSystem(t, t[..., 1:], t[..., 0], np.zeros(2, bool)) for t in (planar, other)]
    _, flags = inverse_jacobian_from_twists(systems, [3, 3], np.array([0.2, 0.2]), np.eye(6)[:, :3])
    assert flags.tolist() == [False, True]


def test_no_bundled_pose_of_the_sweep_is_flagged_constraint_singular(rpr):
    poses = np.zeros((25, 6))
    poses[:, 0], poses[:, 5] = np.linspace(-0.04, 0.04, 25), np.radians(np.linspace(-10, 10, 25))
    assert not np.any(pm_dhj.evaluate(rpr, poses, "x@1; y@2; x@3").status == "constraint-singular")
