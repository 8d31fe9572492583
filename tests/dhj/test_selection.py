import numpy as np
import pytest

from pm_dhj import MotionType, SelectionError, SelectionSpec, compile_selection, evaluate
from pm_dhj.dhj.enumerate import candidate_rows, square_selections
from tests.helpers import pose_of, random_poses

PAPER_S = "z@1+y@(1,2); z@2+y@(2,3); z@3+y@(3,4); z@1+y@(1,4)"
GOOD_S = "y@(1,3); z@1; z@2; z@3"
MOTION = MotionType.parse("TyTzRxRy")


def points_at(model, poses):
    return model.evaluate(np.atleast_2d(poses)).points


def test_spec_round_trip_and_errors():
    spec = SelectionSpec.parse(" z@1 + y@(1, 2) ; -0.5*z@2;z@3 - x@4;y@(1,3)", 4)
    assert str(spec) == "z@1+y@(1,2); -0.5*z@2; z@3-x@4; y@(1,3)"
    for bad, where in [
        ("z@5; z@1; z@2; z@3", "row 1: point 5"),
        ("z@1; q@1; z@2; z@3", "row 2"),
        ("z@1;; z@2; z@3", "row 2: empty"),
        ("z@1 z@2; z@1; z@2; z@3", "row 1"),
        ("y@(1,1); z@1; z@2; z@3", "row 1: a point is repeated"),
    ]:
        with pytest.raises(SelectionError, match=where.replace("(", r"\(")):
            SelectionSpec.parse(bad, 4)


def test_virtual_point_of_points_1_and_3_is_the_centre(model):
    pts = points_at(model, random_poses(np.random.default_rng(0), 5))
    sel = compile_selection(GOOD_S, pts, MOTION)
    assert np.allclose(sel.matrix[:, 0, [1, 7]], 0.5)
    assert np.allclose(sel.reduced[:, :, list(MOTION.dependent)], 0, atol=1e-12)


def test_single_components_give_the_usual_zero_one_selection(model):
    pts = points_at(model, pose_of(0.01, 0.15, 0.3, 0.2))
    sel = compile_selection("y@2; z@1; z@3; z@4", pts, MOTION)
    assert set(np.unique(sel.matrix)) == {0.0, 1.0}
    assert np.all(sel.matrix.sum(axis=-1) == 1)


def test_papers_printed_selection_is_rank_three(model):
    pts = points_at(model, random_poses(np.random.default_rng(1), 20))
    with pytest.raises(
        SelectionError, match=r"rows 1-4 are dependent: columns v_y and v_z of S V_p coincide"
    ):
        compile_selection(PAPER_S, pts, MOTION)
    sel = compile_selection(PAPER_S, pts, MOTION, allow_singular=True)
    ranks = [np.linalg.matrix_rank(r[:, list(MOTION.independent)], tol=1e-9) for r in sel.reduced]
    assert ranks == [3] * 20
    assert np.allclose(sel.reduced[:, :, 1], sel.reduced[:, :, 2])


def test_papers_selection_makes_jdh_singular_everywhere_and_the_fix_does_not(model):
    poses = random_poses(np.random.default_rng(2), 30)
    assert np.all(evaluate(model, poses, PAPER_S, allow_singular=True).status == "singular")
    assert np.all(evaluate(model, poses, GOOD_S).status == "ok")


def test_row_that_keeps_dependent_motion_is_named(model):
    pts = points_at(model, pose_of(0, 0.15, 0.3, 0.2))
    with pytest.raises(SelectionError, match=r"row 2: w_z does not drop out") as info:
        compile_selection("y@(1,3); y@1; z@2; z@3", pts, MOTION)
    assert info.value.row == 2


def test_virtual_point_that_cannot_exist_is_explained(model):
    pts = points_at(model, pose_of(0, 0.15, 0.3, 0.2))
    with pytest.raises(SelectionError, match=r"row 1: term x@\(1,3\): v_x enters"):
        compile_selection("x@(1,3); z@1; z@2; z@3", pts, MOTION)
    # Two points with the same (nonzero) x offset: no affine combination cancels w_z.
    shifted = pts + np.array([0.1, 0.0, 0.0])
    with pytest.raises(SelectionError, match=r"points 2 and 4 have equal x offsets .* cancels w_z"):
        compile_selection("y@(2,4); z@1; z@2; z@3", shifted, MOTION)


def test_wrong_number_of_rows(model):
    with pytest.raises(SelectionError, match="3 rows but the motion TyTzRxRy has 4"):
        compile_selection("y@(1,3); z@1; z@2", points_at(model, pose_of()), MOTION)


def test_enumeration_lists_only_valid_selections_sorted(model):
    pose = pose_of(0.02, 0.15, 0.35, -0.25)
    ev = evaluate(model, pose[None], GOOD_S)
    rows = [t for t, _ in candidate_rows(ev.state.points[0], MOTION)]
    assert "y@(1,3)" in rows and "z@1" in rows and not any(r.startswith("x") for r in rows)
    sels = square_selections(ev.state.points[0], MOTION, ev.Ja[0])
    conds = [s["cond_Jdh"] for s in sels]
    assert len(sels) > 10 and conds == sorted(conds)
    for s in sels[:: max(1, len(sels) // 15)]:
        check = evaluate(model, pose[None], s["selection"])
        assert check.status[0] == "ok"
        assert np.isclose(check.cond_Jdh[0], s["cond_Jdh"], rtol=1e-9)
    assert GOOD_S in [s["selection"] for s in sels]


def test_valid_selections_disagree_on_cond_but_each_is_unit_invariant(model):
    """Erratum 4: the paper's claim of 'the same result' does not hold."""
    pose = pose_of(0.02, 0.15, 0.35, -0.25)
    sels = ["y@(1,3); z@1; z@2; z@3", "y@2; z@1; z@3; z@4"]
    conds_m = [evaluate(model, pose[None], s).cond_Jdh[0] for s in sels]
    conds_mm = [
        evaluate(model.scaled(1000), (pose * [1e3, 1e3, 1e3, 1, 1, 1])[None], s).cond_Jdh[0]
        for s in sels
    ]
    assert np.allclose(conds_m, conds_mm, rtol=1e-9)
    assert abs(conds_m[0] - conds_m[1]) > 1e-3 * conds_m[0]


def test_motion_type_parsing():
    assert MotionType.parse("TzRxRy").dependent == (0, 1, 5)
    assert MotionType.parse("TxTyTzRxRyRz").dependent == ()
    for bad in ("TyTq", "TyTy", "", "tyTz"):
        with pytest.raises(ValueError):
            MotionType.parse(bad)


def test_enumeration_stays_bounded_for_six_dof():
    """63 candidate rows of a 6-UPS would give 68 million selections: only singles are combined."""
    from pm_dhj.dhj.enumerate import MAX_COMBINATIONS, selection_candidates
    from pm_dhj.engines.analytic import GoughStewart6UPS

    gs = GoughStewart6UPS()
    pts = gs.evaluate(gs.home_pose[None] + [0.01, 0, 0, 0.1, 0, 0]).points[0]
    cands, note = selection_candidates(pts, gs.motion)
    assert "pair virtual points left out" in note and all("(" not in text for text, _ in cands)
    assert len(square_selections(pts, gs.motion, candidates=cands)) <= MAX_COMBINATIONS
    with pytest.raises(SelectionError, match="give a selection spec instead"):
        selection_candidates(pts, gs.motion, max_combinations=100)


@pytest.mark.parametrize("kind", ["generic", "analytic"])
@pytest.mark.parametrize("name", ["3-upu", "delta"])
def test_translational_pm_weights_are_the_minimum_norm_ones_whatever_the_round_off(kind, name):
    """On a translational PM the dependent columns (the rotations) are exactly zero, so every
    set of weights summing to 1 gives the same J_dh and the exact problem's minimum-norm
    weights are equal: 1/3 each (pinv of [1 1 1] = 1/3), to 1e-9, at home and at random poses.
    Before, the 3-UPU's home on the URDF engine gave x@(1,2,3) = (0.357, 0.321, 0.321) and 1/3
    a millimetre away: the weights followed 1e-17 of round-off in the point coordinates."""
    from pm_dhj.model.registry import make_engine

    engine = make_engine(kind, "m", name)
    poses = np.tile(engine.home_pose, (6, 1))
    poses[1, 0] += 0.001
    poses[2:, :3] += np.random.default_rng(5).uniform(-0.03, 0.03, (4, 3))
    ev = evaluate(engine, poses)
    assert ev.status.tolist().count("ok") == len(poses)
    for row in range(3):  # x@(1,2,3); y@(1,2,3); z@(1,2,3): component `row` of each point
        weights = ev.S[:, row, row::3]
        np.testing.assert_allclose(weights, 1.0 / 3.0, rtol=0, atol=1e-9)
