"""The compiled kinematic tree against Pinocchio, its reference: every bundled model, every joint
type it compiles, the log maps, and the closure it feeds."""

import warnings

import numpy as np
import pinocchio as pin
import pytest

from pm_dhj.core.rotations import log3
from pm_dhj.kinematics.batched import PoseClosure
from pm_dhj.kinematics.compiled import CompiledLoops, compile_tree, log6
from pm_dhj.model import BUNDLED_MODEL, load
from pm_dhj.model.registry import BUNDLED_MJCF
from tests.helpers import DATA, GEPETTO, ROOT

MODELS = sorted((ROOT / "models" / "urdf").glob("*.urdf")) + [
    BUNDLED_MJCF,
    DATA / "planar" / "pm_3rpr.urdf",
    *([GEPETTO / "5bar_linkage" / "robot.urdf", GEPETTO / "robot_delta" / "robot.urdf"]
      if GEPETTO.is_dir() else []),
]
TOL = 1e-12


def _random_configurations(model, home, rng, n=6, spread=0.6):
    return np.array(
        [pin.integrate(model, home, spread * rng.standard_normal(model.nv)) for _ in range(n)]
    )


def _pinocchio_reference(model, q, constraint_models=()):
    """Placements, ``data.J``, loop residuals and Jacobians of Pinocchio at one ``q``."""
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    res, jac = [], []
    for cm in constraint_models:
        cd = cm.createData()
        cm.calc(model, data, cd)
        res.append(cd.constraint_position_error.copy())
        jac.append(cm.jacobian(model, data, cd).copy())
    rot = np.array([m.rotation for m in data.oMi])
    trans = np.array([m.translation for m in data.oMi])
    loops = (np.concatenate(res), np.concatenate(jac)) if res else (None, None)
    return rot, trans, data.J.copy(), loops


def _assert_tree_matches(model, qs, scale, constraint_models=()):
    tree = compile_tree(model)
    assert tree is not None
    frames = tree.placements(qs)
    jw = tree.jacobians(frames)
    loops = CompiledLoops(tree, constraint_models) if constraint_models else None
    if loops is not None:
        res, jac = loops.jacobian(frames, jw)
    rng = np.random.default_rng(3)
    for k, q in enumerate(qs):
        rot, trans, ref_j, (ref_res, ref_jac) = _pinocchio_reference(model, q, constraint_models)
        assert np.abs(frames[:, k, :, :3] - rot).max() <= TOL
        assert np.abs(frames[:, k, :, 3] - trans).max() <= TOL * scale
        assert np.abs(jw[k] - ref_j).max() <= TOL * max(scale, 1.0)
        if loops is not None:
            assert np.abs(res[k] - ref_res).max() <= TOL * max(scale, 1.0)
            assert np.abs(jac[k] - ref_jac).max() <= TOL * max(scale, 1.0)
        dq = 0.8 * rng.standard_normal(model.nv)
        moved = tree.integrate(q[None], dq[None])[0]
        assert np.abs(moved - pin.integrate(model, q, dq)).max() <= TOL * max(scale, 1.0)
        other = qs[(k + 1) % len(qs)]
        step = tree.difference(q[None], other[None])[0]
        assert np.abs(step - pin.difference(model, q, other)).max() <= TOL * max(scale, 1.0)


@pytest.mark.parametrize("path", MODELS, ids=lambda p: p.parent.name + "/" + p.name)
def test_every_bundled_model_compiles_to_pinocchios_numbers(path):
    """Placements, ``data.J``, the anchor constraints' residuals and Jacobians, integrate and
    difference: the compiled tree equals Pinocchio to 1e-12 (lengths relative to the model)."""
    clm = load(path)
    qs = _random_configurations(clm.model, clm.q_home, np.random.default_rng(1))
    _assert_tree_matches(clm.model, qs, clm.size, clm.constraint_models)


def test_mm_model_compiles_like_the_m_model():
    clm = load(BUNDLED_MODEL, length_unit="mm")
    qs = _random_configurations(clm.model, clm.q_home, np.random.default_rng(2))
    _assert_tree_matches(clm.model, qs, clm.size, clm.constraint_models)


def _hand_built_model():
    """Every compiled joint type, nested: free-flyer, spherical, unbounded and unaligned
    revolutes, unaligned prismatic, with non-trivial joint placements; two loops."""
    model = pin.Model()
    rng = np.random.default_rng(7)

    def placement():
        return pin.SE3(pin.exp3(rng.standard_normal(3)), rng.standard_normal(3))

    axis = np.array([0.3, -0.4, 0.866])
    axis /= np.linalg.norm(axis)
    free = model.addJoint(0, pin.JointModelFreeFlyer(), placement(), "free")
    ball = model.addJoint(free, pin.JointModelSpherical(), placement(), "ball")
    wheel = model.addJoint(ball, pin.JointModelRUBY(), placement(), "wheel")
    unbounded = pin.JointModelRevoluteUnboundedUnaligned()
    unbounded.axis = axis
    hinge = model.addJoint(wheel, unbounded, placement(), "h")
    slide = model.addJoint(0, pin.JointModelPrismaticUnaligned(axis), placement(), "slide")
    turn = model.addJoint(slide, pin.JointModelRevoluteUnaligned(-axis), placement(), "turn")
    tip = model.addJoint(turn, pin.JointModelPY(), placement(), "tip")
    loops = [
        pin.PointAnchorConstraintModel(model, hinge, placement(), tip, placement()),
        pin.FrameAnchorConstraintModel(model, ball, placement(), 0, placement()),
    ]
    return model, loops


def test_every_compiled_joint_type_matches_pinocchio():
    model, loops = _hand_built_model()
    rng = np.random.default_rng(4)
    qs = np.array([pin.normalize(model, rng.standard_normal(model.nq)) for _ in range(6)])
    _assert_tree_matches(model, qs, 1.0, loops)


def test_a_joint_type_it_does_not_know_is_left_to_pinocchio():
    model = pin.Model()
    model.addJoint(0, pin.JointModelPlanar(), pin.SE3.Identity(), "planar")
    assert compile_tree(model) is None


@pytest.mark.parametrize("angle", [0.0, 1e-12, 1e-7, 1e-4, 1e-3, 0.3, 2.0, np.pi - 1e-3, np.pi])
def test_log_maps_match_pinocchio_from_zero_to_a_half_turn(angle):
    axis = np.array([0.2, -0.9, 0.4]) / np.linalg.norm([0.2, -0.9, 0.4])
    rot = pin.exp3(angle * axis)
    ref = pin.log3(rot)
    got = log3(rot[None])[0]
    if angle == np.pi:  # +-pi n are the same rotation
        assert min(np.abs(got - ref).max(), np.abs(got + ref).max()) <= 1e-9
        return
    assert np.abs(got - ref).max() <= 1e-12 * max(1.0, angle) + (1e-9 if angle > 3 else 0.0)
    placement = pin.SE3(rot, np.array([0.3, -0.1, 0.7]))
    v, w = log6(rot[None], placement.translation[None])
    ref6 = pin.log6(placement).vector
    assert np.abs(np.concatenate([v[0], w[0]]) - ref6).max() <= (1e-12 if angle < 3 else 1e-8)


def test_the_compiled_closure_gives_the_pinocchio_closures_solutions():
    """Same targets and starts, both kinematics back ends: same convergence, configurations
    within 1e-12 of each other (the same Newton iterations up to round-off)."""
    clm = load(BUNDLED_MODEL)
    rng = np.random.default_rng(9)
    targets = np.tile(clm.home_pose, (20, 1))
    targets[:, [1, 2, 3, 4]] += rng.uniform(-1, 1, (20, 4)) * [0.02, 0.02, 0.5, 0.5]
    targets[0, 1] = 5.0  # unreachable: neither converges
    starts = np.tile(clm.q_home, (20, 1))
    fast = PoseClosure(clm).solve(targets, starts)
    reference = PoseClosure(clm, compiled=False).solve(targets, starts)
    assert PoseClosure(clm).tree is not None and PoseClosure(clm, compiled=False).tree is None
    assert np.array_equal(fast.converged, reference.converged) and not fast.converged[0]
    ok = fast.converged
    assert np.abs(fast.q[ok] - reference.q[ok]).max() <= 1e-12
    assert np.abs(fast.joint_jacobian[ok] - reference.joint_jacobian[ok]).max() <= 1e-12
    assert np.abs(fast.loop_jacobian[ok] - reference.loop_jacobian[ok]).max() <= 1e-12


def test_broken_starts_stop_their_poses_quietly():
    """A zero or non-finite quaternion, a NaN or infinite joint: those poses end unconverged
    (the sanity test), without a warning or an error from NumPy or SciPy; the others close."""
    clm = load(BUNDLED_MODEL)
    starts = np.tile(clm.q_home, (4, 1))
    starts[0, 3:7], starts[1, 5], starts[2, 8] = 0.0, np.nan, np.inf
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        solution = PoseClosure(clm).solve(np.tile(clm.home_pose, (4, 1)), starts)
    assert solution.converged.tolist() == [False, False, False, True]


def test_least_squares_steps_are_lstsqs_batched():
    """Redundant or rank-deficient systems (over-constrained loops): the batched truncated
    minimum-norm step equals NumPy's ``lstsq(rcond=1e-9)`` pose by pose."""
    from pm_dhj.kinematics.batched import newton_steps

    rng = np.random.default_rng(0)
    jac = rng.standard_normal((20, 18, 15))
    jac[:, 15:] = jac[:, :3]  # redundant rows
    jac[:10, :, 14] = jac[:10, :, 13]  # and a lost column on half of them
    rhs = rng.standard_normal((20, 18))
    steps = newton_steps(jac, rhs, np.full(15, 1e-6))
    for k in range(20):
        ref = np.linalg.lstsq(jac[k], rhs[k], rcond=1e-9)[0]
        assert np.abs(steps[k] - ref).max() <= 1e-12 * max(1.0, np.abs(ref).max())
