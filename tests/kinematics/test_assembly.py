"""Robust assembly: homes far from closed, loops inconsistent by construction, and the one-line
errors that say which case a failure is."""

import shutil
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import pm_dhj
from pm_dhj.build.closed_loop import INCONSISTENT_LIMIT
from pm_dhj.kinematics import closure
from pm_dhj.kinematics.assembly import assemble
from tests.helpers import GEPETTO, needs_gepetto

FIVE_BAR = GEPETTO / "5bar_linkage"
FIVE_BAR_TASK = Path(__file__).parents[1] / "data" / "conformance" / "5bar_linkage.pm.yaml"
LINK = 0.1


def chain(n):
    """An open spatial chain of ``n`` links (alternating z and y axes) whose tip must meet
    the base: straight (singular, 0.1 n m from closed) at its zero configuration."""
    model = pin.Model()
    parent = 0
    for k in range(n):
        joint = pin.JointModelRZ() if k % 2 == 0 else pin.JointModelRY()
        offset = pin.SE3(np.eye(3), np.array([LINK if k else 0.0, 0.0, 0.0]))
        parent = model.addJoint(parent, joint, offset, f"j{k + 1}")
        model.appendBodyToJoint(parent, pin.Inertia.FromSphere(1.0, 0.01), pin.SE3.Identity())
    tip = pin.SE3(np.eye(3), np.array([LINK, 0.0, 0.0]))
    loop = pin.PointAnchorConstraintModel(model, parent, tip, 0, pin.SE3.Identity())
    loop.name = "ring"
    return model, [loop]


def residual(engine, q):
    data, cdatas = engine.new_data()
    r, _ = closure.constraint_residual(engine, data, cdatas, q)
    return np.abs(engine.constraint_weights * r).max()


@pytest.mark.parametrize("n", [6, 8])
def test_a_start_far_from_closed_is_assembled_where_gauss_newton_is_stuck(n):
    model, loops = chain(n)
    engine = pm_dhj.from_pinocchio(
        model, loops, actuated=["j1", "j2", "j3"], platform=None, points=None
    )
    assert residual(engine, engine.q_home) <= 1e-10
    with pytest.raises(pm_dhj.ClosureError, match="does not close"):
        closure.close_loops(engine, pin.neutral(engine.model))  # the plain pose solver
    again = pm_dhj.from_pinocchio(
        model, loops, actuated=["j1", "j2", "j3"], platform=None, points=None
    )
    assert np.array_equal(again.q_home, engine.q_home)  # deterministic restarts


@needs_gepetto
def test_the_same_start_assembles_alike_in_m_and_mm(tmp_path):
    """From a regular start far from closed the m and mm models reach the same home (from a
    singular one, like the straight chain, round-off picks the direction: both close)."""
    task = tmp_path / "far.pm.yaml"
    far = {
        "mot1": 1.0,
        "free1": -2.0,
        "closedloop1_A": 1.0,
        "mot2": -1.0,
        "free2": 2.0,
        "closedloop1_B": -1.0,
    }
    task.write_text("home_q: {" + ", ".join(f"{k}: {v}" for k, v in far.items()) + "}\n")
    metre = pm_dhj.load(FIVE_BAR / "robot.urdf", task=task)
    milli = pm_dhj.load(FIVE_BAR / "robot.urdf", "mm", task=task)
    assert np.allclose(metre.q_home, milli.q_home, atol=1e-9)
    model, loops = chain(6)
    kw = dict(actuated=["j1", "j2", "j3"], platform=None, points=None)
    for unit in ("m", "mm"):
        engine = pm_dhj.from_pinocchio(model, loops, length_unit=unit, **kw)
        assert residual(engine, engine.q_home) <= 1e-10


def _five_bar_out_of_plane(tmp_path, offset):
    """Gepetto's five-bar with its rigid (6D, over-constrained) loop's second frame moved
    ``offset`` m along the joint axes: no planar motion can take it back."""
    folder = tmp_path / "five_bar"
    shutil.copytree(FIVE_BAR, folder)
    urdf = folder / "robot.urdf"
    old = '-0.45999999999999985345 0.050000000000000002776"'
    text = urdf.read_text()
    assert old in text
    urdf.write_text(text.replace(old, f'-0.45999999999999985345 {0.05 + offset!r}"'))
    return urdf


@needs_gepetto
@pytest.mark.parametrize("unit", ["m", "mm"])
def test_cad_rounded_over_constraint_closes_in_the_least_squares_sense(tmp_path, unit):
    exact = pm_dhj.load(FIVE_BAR / "robot.urdf", unit, task=FIVE_BAR_TASK)
    rounded = pm_dhj.load(_five_bar_out_of_plane(tmp_path, 1e-7), unit, task=FIVE_BAR_TASK)
    warning = next(w for w in rounded.warnings if "inconsistent by construction" in w)
    assert "loop loop_1" in warning and ("1e-07 m" if unit == "m" else "0.0001 mm") in warning
    assert rounded.mobility == exact.mobility
    assert residual(rounded, rounded.q_home) <= 1e-12  # the anchors moved onto each other
    q = exact.q_home[exact.actuated_idx_q]
    a = pm_dhj.query(exact, actuated=q)
    b = pm_dhj.query(rounded, actuated=q)
    assert np.abs(a.Ja - b.Ja).max() <= 1e-5 * np.abs(a.Ja).max()


@pytest.mark.parametrize("unit", ["m", "mm"])
def test_loops_that_do_not_agree_beyond_the_rule_are_inconsistent(tmp_path, unit):
    path = _five_bar_out_of_plane(tmp_path, 1e-3)
    with pytest.raises(pm_dhj.ModelError) as info:
        pm_dhj.load(path, unit)
    message = str(info.value)
    assert "\n" not in message and message.startswith(str(path))
    for words in (
        "the loops are inconsistent",
        "loop loop_1",
        "least-squares optimum",
        f"{INCONSISTENT_LIMIT:g} model sizes",
    ):
        assert words in message, message


def test_an_unreachable_assembly_says_the_solver_did_not_find_it():
    """A chain too short to reach its anchor: no assembly exists and the least-squares
    point is regular (the loop Jacobian has full rank there): 'did not find'."""
    model, loops = chain(3)
    far = pin.PointAnchorConstraintModel(
        model,
        3,
        pin.SE3(np.eye(3), np.array([LINK, 0, 0])),
        0,
        pin.SE3(np.eye(3), np.array([5.0, 0.0, 0.0])),
    )
    far.name = "too_far"
    with pytest.raises(pm_dhj.ModelError) as info:
        pm_dhj.from_pinocchio(model, [far], actuated=["j1"], platform=None, points=None)
    message = str(info.value)
    assert "\n" not in message and "too_far" in message
    assert "did not find an assembly" in message or "inconsistent" in message


def test_assemble_is_bounded_and_returns_the_best_point():
    model, loops = chain(6)
    engine = pm_dhj.from_pinocchio(
        model, loops, actuated=["j1"], platform=None, points=None, closure_tolerance=1e-8
    )
    assert engine.closure_tolerance == 1e-8

    class Problem:
        weights = engine.constraint_weights
        step_weights = engine.step_weights
        calls = 0

        def evaluate(self, q):
            Problem.calls += 1
            data, cdatas = engine.new_data()
            return closure.constraint_residual(engine, data, cdatas, q)

        def integrate(self, q, dq):
            return pin.integrate(engine.model, q, dq)

    result = assemble(Problem(), pin.neutral(engine.model), 1e-30)  # never met
    assert result.status in ("inconsistent", "not found", "closed")
    assert Problem.calls < 50_000


@pytest.mark.parametrize("unit", ["m", "mm"])
def test_a_rounded_planar_pm_gives_the_exact_ones_index(tmp_path, unit):
    """The bundled planar 3-RRR with one weld's anchor 1e-7 m off its plane: accepted, and the
    platform tilted by the rounding leaks its dependent motions into S V_p at that level only,
    so the selection stays valid and cond(J_dh) is the exact model's (1e-9)."""
    from pm_dhj.model.registry import MECHANISMS

    text = MECHANISMS["3-rrr"].urdf.read_text()
    old = '<pm:frame link="platform" xyz="0 0.15 0"'
    assert old in text
    path = tmp_path / "rrr.urdf"
    path.write_text(text.replace(old, '<pm:frame link="platform" xyz="0 0.15 1e-07"'))
    rounded, exact = pm_dhj.load(path, unit), pm_dhj.load("3-rrr", unit)
    assert any("inconsistent by construction" in w for w in rounded.warnings)
    pose = exact.home_pose + np.r_[0.01 * exact.size, 0, 0, 0, 0, 0.05]
    a, b = pm_dhj.query(exact, pose=pose), pm_dhj.query(rounded, pose=pose)
    assert b.status == "ok" and b.cond_Jdh == pytest.approx(a.cond_Jdh, rel=1e-9)


def _five_bar_rounded_axes(tmp_path, tilt=1e-7):
    """The out-of-plane five-bar (1e-7 m) with one axis also tilted by ``tilt`` rad, as CAD
    rounding leaves it: the loop Jacobian's exact zeros become singular values of 1e-7
    relative, along which damped least squares crawls (issue 29, item 11: the PlaCo SPM)."""
    urdf = _five_bar_out_of_plane(tmp_path, 1e-7)
    lines = urdf.read_text().split("\n")
    axes = [k for k, line in enumerate(lines) if '<axis xyz="0 0 1" />' in line]
    lines[axes[1]] = lines[axes[1]].replace('"0 0 1"', f'"{tilt!r} 0 1"')
    urdf.write_text("\n".join(lines))
    return urdf


@pytest.mark.parametrize("unit", ["m", "mm"])
def test_the_cad_rule_fires_where_rounding_hides_the_least_squares_optimum(tmp_path, unit):
    """Below INCONSISTENT_LIMIT model sizes, the least-squares optimum of over-constrained
    loops is accepted with its warning, as documented, though rounded-away zeros of the loop
    Jacobian stop damped least squares short of it ('did not find an assembly' before)."""
    path = _five_bar_rounded_axes(tmp_path)
    engine = pm_dhj.load(path, unit, task=FIVE_BAR_TASK)
    warning = next(w for w in engine.warnings if "inconsistent by construction" in w)
    assert "loop loop_1" in warning
    assert 0 < engine.assembly_residual <= INCONSISTENT_LIMIT
    exact = pm_dhj.load(FIVE_BAR / "robot.urdf", unit, task=FIVE_BAR_TASK)
    q = exact.q_home[exact.actuated_idx_q]
    a = pm_dhj.query(exact, actuated=q)
    b = pm_dhj.query(engine, actuated=q)
    assert b.status == "ok"
    assert np.abs(a.Jdh - b.Jdh).max() <= 1e-5 * np.abs(a.Jdh).max()
