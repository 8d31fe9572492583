"""The generic URDF/Pinocchio path against the analytic model and finite differences."""

import numpy as np
import pytest

from pm_dhj import Pm2PUS2PRS, evaluate
from pm_dhj.cli import main
from pm_dhj.core.conventions import euler_rate_matrix
from pm_dhj.core.errors import InputError
from pm_dhj.dhj.forward_jacobian import forward_jacobian
from pm_dhj.kinematics.batched import close_at_pose
from pm_dhj.kinematics.closure import close_at_actuators, constraint_residual
from pm_dhj.model import BUNDLED_MODEL, load
from pm_dhj.model.generator import pm_2pus_2prs_urdf
from tests.helpers import GEPETTO, assert_text_close, needs_gepetto, random_poses

SEL = "y@(1,3); z@1; z@2; z@3"
MM = np.array([1e3, 1e3, 1e3, 1, 1, 1])


@pytest.fixture(scope="module")
def urdf_m():
    return load(BUNDLED_MODEL)


@pytest.fixture(scope="module")
def urdf_mm():
    return load(BUNDLED_MODEL, length_unit="mm")


def test_committed_model_equals_generator_output(tmp_path):
    assert_text_close(pm_2pus_2prs_urdf(), BUNDLED_MODEL.read_text())
    out = tmp_path / "m.urdf"
    assert main(["model", "2pus-2prs", "-o", str(out)]) == 0
    assert_text_close(out.read_text(), BUNDLED_MODEL.read_text())
    assert main(["model", "2pus-2prs", "--ra", "250mm", "-o", str(out)]) == 0
    assert "0.25" in out.read_text() and out.read_text() != BUNDLED_MODEL.read_text()


def test_bundled_model_loads_with_mobility_four(urdf_m, urdf_mm):
    assert urdf_m.mobility == 4 and urdf_m.motion.name == "TyTzRxRy"
    assert urdf_m.actuated == ("slider_1", "slider_2", "slider_3", "slider_4")
    assert [lb.closure_kind for lb in urdf_m.limbs] == ["spherical"] * 4
    assert urdf_m.visual_model is not None and urdf_m.visual_model.ngeoms > 10
    # mm rescales every length: prismatic joint values and the free-flyer position
    mask = urdf_m.length_q
    assert np.allclose(urdf_mm.q_home[mask], 1e3 * urdf_m.q_home[mask])
    assert np.allclose(urdf_mm.q_home[~mask], urdf_m.q_home[~mask])


@pytest.mark.parametrize("unit, scale", [("m", 1.0), ("mm", 1e3)])
def test_generic_equals_analytic_at_200_random_poses(urdf_m, urdf_mm, unit, scale):
    clm = urdf_m if unit == "m" else urdf_mm
    poses = random_poses(np.random.default_rng(10), 200) * (MM if unit == "mm" else 1)
    gen = evaluate(clm, poses, SEL)
    ana = evaluate(Pm2PUS2PRS().scaled(scale), poses, SEL)
    ok = (ana.status == "ok") & (ana.cond_Jdh < 1e6)
    assert ok.sum() >= 195 and np.all(gen.status[ok] == "ok")
    for name in ("GT", "Ja", "Jdh"):
        g, a = getattr(gen, name)[ok], getattr(ana, name)[ok]
        rel = np.abs(g - a).max(axis=(1, 2)) / np.abs(a).max(axis=(1, 2))
        assert rel.max() <= 1e-8, (name, rel.max())
    for name in ("cond_G", "cond_Jdh"):
        g, a = getattr(gen, name)[ok], getattr(ana, name)[ok]
        assert np.max(np.abs(g - a) / a) <= 1e-8, name
    assert np.allclose(gen.state.q[ok], ana.state.q[ok], rtol=1e-9, atol=1e-9 * scale)


def test_closure_residual_is_below_tolerance(urdf_m):
    pose = np.array([0, 0.02, 0.13, 0.4, -0.3, 0])
    q, solved = close_at_pose(urdf_m, pose, urdf_m.q_home)
    res, _ = constraint_residual(urdf_m, *urdf_m.new_data(), q)
    assert np.abs(res).max() <= 1e-10
    assert np.allclose(solved[[1, 2, 3, 4]], pose[[1, 2, 3, 4]], atol=1e-10)
    assert abs(solved[0]) < 1e-10 and abs(solved[5]) < 1e-10


def test_forward_closure_recovers_the_pose_from_a_warm_start(urdf_m):
    """The assembly mode comes from the guess: start from a neighbouring pose's closure (the
    bundled home lies on the singular line y = rx = 0, where the modes meet)."""
    pose = np.array([0, -0.03, 0.17, -0.5, 0.2, 0])
    q_act = Pm2PUS2PRS().inverse_kinematics(pose[None]).q[0]
    guess, _ = close_at_pose(urdf_m, pose + [0, 0.01, -0.01, 0.1, -0.1, 0], urdf_m.q_home)
    _, solved = close_at_actuators(urdf_m, q_act, guess)
    assert np.allclose(solved, pose, atol=1e-9)


def test_generic_forward_jacobian_matches_finite_differences(urdf_m):
    pose = np.array([0, 0.03, 0.15, 0.35, -0.25, 0])
    state = urdf_m.evaluate(pose[None])
    ja = forward_jacobian(state.inverse_jacobian_t, 4)[0]
    q0, _ = close_at_pose(urdf_m, pose, urdf_m.q_home)
    h = 1e-6
    for k in range(4):
        poses = [
            close_at_actuators(urdf_m, state.q[0] + s * h * np.eye(4)[k], q0)[1] for s in (1, -1)
        ]
        dp = (poses[0] - poses[1]) / (2 * h)
        twist = np.r_[dp[:3], euler_rate_matrix(pose[3], pose[4]) @ dp[3:]]
        assert np.allclose(ja[:, k], twist, rtol=1e-5, atol=1e-6 * np.abs(ja).max())


def test_singular_line_is_flagged_by_generic_engine(urdf_m):
    poses = np.array([[0, 0, 0.15, 0.0, ry, 0] for ry in (-0.6, 0.0, 0.4)])
    ev = evaluate(urdf_m, poses, SEL)
    assert list(ev.status) == ["singular"] * 3


def test_unreachable_pose_is_marked_and_the_batch_goes_on(urdf_m):
    poses = np.array(
        [[0, 0.01, 0.15, 0.2, 0.1, 0], [0, 0.9, 0.15, 0, 0, 0], [0, 0.0, 0.15, 0.3, 0.2, 0]]
    )
    ev = evaluate(urdf_m, poses, SEL)
    assert list(ev.status) == ["ok", "unreachable", "ok"]
    assert ev.problems[1].startswith("limb ")


@needs_gepetto
@pytest.mark.parametrize("name, nv, mobility", [("5bar_linkage", 6, 3), ("robot_delta", 14, 5)])
def test_gepetto_fixtures_load_close_and_report_mobility(name, nv, mobility):
    import pinocchio as pin

    clm = load(GEPETTO / name / "robot.urdf")
    assert clm.model.nv == nv and clm.mobility == mobility
    start, _ = constraint_residual(clm, *clm.new_data(), pin.neutral(clm.model))
    closed, _ = constraint_residual(clm, *clm.new_data(), clm.q_home)
    assert np.abs(start).max() > 1e-3 and np.abs(closed).max() <= 1e-10


def test_closure_jacobians_match_finite_differences(urdf_m):
    """The Newton system's Jacobian (Pinocchio loop constraints + Euler-rate task rows) against
    central differences of its residual, at a closed configuration."""
    import pinocchio as pin

    from pm_dhj.kinematics.batched import PoseClosure

    pose = np.array([0, 0.02, 0.14, 0.3, -0.2, 0])
    q, _ = close_at_pose(urdf_m, pose, urdf_m.q_home)
    problem = PoseClosure(urdf_m)

    def residual(config):
        r, j, _ = problem.evaluate(config[None], pose[None])
        return r[0], j[0]

    _, jac = residual(q)
    h = 1e-6
    fd = np.zeros_like(jac)
    for k in range(urdf_m.model.nv):
        step = np.zeros(urdf_m.model.nv)
        step[k] = h
        r_plus = residual(pin.integrate(urdf_m.model, q, step))[0].copy()
        r_minus = residual(pin.integrate(urdf_m.model, q, -step))[0].copy()
        fd[:, k] = (r_plus - r_minus) / (2 * h)
    assert np.abs(fd - jac).max() <= 1e-6 * np.abs(jac).max()


def test_query_at_a_pose_and_at_actuator_values(urdf_m):
    import pm_dhj

    pose = np.array([0, 0.02, 0.15, 0.3, -0.2, 0])
    by_pose = pm_dhj.query(urdf_m, pose=pose)
    assert by_pose.status == "ok" and by_pose.Jdh.shape == (4, 4) and by_pose.selection == SEL
    ref = pm_dhj.query(Pm2PUS2PRS(), pose=pose)
    assert np.isclose(by_pose.cond_Jdh, ref.cond_Jdh, rtol=1e-9)
    by_q = pm_dhj.query(urdf_m, actuated=by_pose.q)
    assert np.allclose(by_q.pose, pose, atol=1e-9) and np.isclose(
        by_q.cond_Jdh, by_pose.cond_Jdh, rtol=1e-8
    )
    with pytest.raises(pm_dhj.InputError, match="exactly one"):
        pm_dhj.query(urdf_m)
    with pytest.raises(pm_dhj.InputError, match="4 actuated joints"):
        pm_dhj.query(urdf_m, actuated=[0.1, 0.2])
    with pytest.raises(pm_dhj.UnreachablePoseError):
        pm_dhj.query(urdf_m, pose=[0, 0.9, 0.15, 0, 0, 0])


def test_actuation_wrench_with_a_force_and_a_couple_constraint():
    """A limb whose constraints are one force and one couple: the actuation wrench's force part
    is orthogonal to the constraint force, its moment part to the constraint couple."""
    from pm_dhj.kinematics.screws import actuation_wrench

    rng = np.random.default_rng(3)
    force = np.r_[rng.normal(size=3), rng.normal(size=3)]
    couple = np.r_[np.zeros(3), rng.normal(size=3)]
    guess = rng.normal(size=6)
    rows = np.array([force, couple, guess])
    twist = np.linalg.lstsq(rows, [0.0, 0.0, 1.0], rcond=None)[0]  # reciprocal to both constraints
    basis = np.linalg.qr(rows.T)[0]
    out = actuation_wrench(
        basis[None],
        twist[None],
        np.stack([force, couple], axis=1)[None],
        np.array([[True, False]]),
        np.ones((1, 6)),
    )[0]
    assert np.isclose(out @ twist, 1.0)
    assert abs(out[:3] @ force[:3]) < 1e-12 and abs(out[3:] @ couple[3:]) < 1e-12
    assert np.linalg.matrix_rank(np.c_[basis, out], tol=1e-9) == 3


def test_a_batched_solve_equals_each_pose_alone(urdf_m):
    """Each pose of a batch follows exactly its own iterations: the batch composition (hence the
    split of a sweep among processes) cannot change a result."""
    from pm_dhj.kinematics.batched import PoseClosure

    rng = np.random.default_rng(5)
    targets = np.tile(urdf_m.home_pose, (12, 1))
    targets[:, [1, 2, 3, 4]] += rng.uniform(-1, 1, (12, 4)) * [0.02, 0.02, 0.4, 0.4]
    starts = np.tile(urdf_m.q_home, (12, 1))
    together = PoseClosure(urdf_m).solve(targets, starts)
    assert together.converged.all()
    for k in range(12):
        alone = PoseClosure(urdf_m).solve(targets[k : k + 1], starts[k : k + 1])
        assert np.array_equal(alone.q[0], together.q[k]) and np.array_equal(
            alone.pose[0], together.pose[k]
        )


def test_segments_are_solved_independently(urdf_m):
    """A sweep row (one segment) gives the same numbers alone and beside other rows."""
    rows = [
        np.array([[0, y, 0.15, rx, ry, 0] for ry in np.radians(np.linspace(-30, 30, 7))])
        for y, rx in ((0.0, 0.2), (0.01, -0.3), (-0.01, 0.5))
    ]
    together = urdf_m.evaluate(np.concatenate(rows), segments=[7, 7, 7])
    for k, row in enumerate(rows):
        alone = urdf_m.evaluate(row, segments=[7])
        assert np.array_equal(alone.reachable, together.reachable[7 * k : 7 * k + 7])
        assert np.array_equal(alone.configurations, together.configurations[7 * k : 7 * k + 7])
    with pytest.raises(InputError, match="do not cover"):
        urdf_m.evaluate(rows[0], segments=[3, 3])
