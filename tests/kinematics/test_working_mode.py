"""Working modes: every pose's numbers come from the home's working mode, whatever its
neighbours in a sweep are, on both engines (issue 24's Delta row and 2RUS-2RRS pose, and wide
grids of every bundled mechanism against the closed forms)."""

import numpy as np
import pytest

import pm_dhj
from pm_dhj.kinematics.batched import PoseClosure
from pm_dhj.kinematics.working_mode import branch_signs, same_mode
from pm_dhj.model import MECHANISMS
from pm_dhj.study.grid import Grid

COORDS = ("x", "y", "z", "rx", "ry", "rz")


def _compare(name, grid):
    a = pm_dhj.sweep(name, grid, units="m", engine="analytic", progress=False, limits=False)
    g = pm_dhj.sweep(name, grid, units="m", engine="generic", progress=False, limits=False)
    sa, sg = a.data["m"]["status"], g.data["m"]["status"]
    both = (sa == "ok") & (sg == "ok") & (a.data["m"]["cond_Jdh"] < 1e6)
    return a.data["m"], g.data["m"], both, g


def test_the_delta_row_keeps_the_homes_working_mode_after_unreachable_poses():
    ys = np.linspace(0.12, 0.25, 14)
    grid = Grid([0.0], [0.25], ys, [0.2], coords=("rz", "x", "y", "z"))
    a, g, both, result = _compare("delta", grid)
    assert both.sum() >= 9
    assert np.allclose(g["q"][both], a["q"][both], rtol=0, atol=1e-9)
    assert np.allclose(g["cond_Jdh"][both], a["cond_Jdh"][both], rtol=1e-8)
    clm = pm_dhj.load(MECHANISMS["delta"].urdf)
    alone = pm_dhj.query(clm, {"x": 0.25, "y": 0.18, "z": 0.2}, limits=False)
    at = np.flatnonzero(np.isclose(ys, 0.18))[0]
    sweep_q = g["q"].reshape(-1, 3)[at]
    assert np.allclose(alone.q, sweep_q, atol=1e-9)
    assert alone.q[0] == pytest.approx(-1.5733, abs=1e-4)


def test_both_engines_pick_the_same_branch_of_the_2rus_2rrs():
    pose = {"y": 0.0092, "z": 0.0455, "rx": 0.7842, "ry": 0.7011}
    values = {}
    for kind in ("generic", "analytic"):
        engine = pm_dhj.make_engine(kind, "m", "2rus-2rrs")
        values[kind] = pm_dhj.query(engine, pose, limits=False)
    assert values["generic"].cond_Jdh == pytest.approx(values["analytic"].cond_Jdh, rel=1e-8)
    assert np.allclose(values["generic"].q, values["analytic"].q, atol=1e-9)


def _wide_grid(name, n=7):
    """Maps over two independent coordinates, +-0.15 m / +-50 deg about home (n x n), in two
    layers of a third: at home and at home + 0.15 m / 50 deg. (The layers were once at both
    extremes, -span and +span: on the planar mechanisms most of those poses are unreachable, and
    an unreachable pose costs the generic closure its 50 iterations; the map keeps the width.)"""
    closed = MECHANISMS[name].closed_form()
    home = closed.home_pose
    names = [COORDS[k] for k in closed.motion.independent]

    def span(c):
        return 0.15 if c in ("x", "y", "z") else np.radians(50)

    def axis(c, count):
        return home[COORDS.index(c)] + np.linspace(-span(c), span(c), count)

    def layer(c):
        return home[COORDS.index(c)] + np.array([0.0, span(c)])

    maps, layers = names[-2:], names[:-2][-2:]
    fixed = [c for c in COORDS if c not in maps and c not in layers]
    coords = (fixed + layers)[-2:] + maps
    values = [layer(c) if c in layers else [home[COORDS.index(c)]] for c in coords[:2]]
    return Grid(*values, *(axis(c, n) for c in maps), coords=tuple(coords))


@pytest.mark.parametrize("name", list(MECHANISMS))
def test_generic_equals_the_closed_form_over_a_wide_grid(name):
    # 5 x 5 maps over the full span (7 x 7 doubled the time, most of it on unreachable poses)
    a, g, both, _ = _compare(name, _wide_grid(name, n=5))
    assert both.sum() >= 20, name
    assert np.allclose(g["cond_Jdh"][both], a["cond_Jdh"][both], rtol=1e-7), name
    # the same configuration, revolute actuators on the same turn: along a z line of the
    # Delta's wide grid the generic sweep's q1 once wound up by whole turns (-0.65 + 8 pi, ...
    # 126 rad); revolute values are now reported on one turn. (This raw comparison was a
    # separate test on a 7 x 7 Delta grid: 20 s for a check that this grid makes as well.)
    assert np.allclose(g["q"][both], a["q"][both], rtol=0, atol=1e-8), name
    ok_a_only = (a["status"] == "ok") & (g["status"] != "ok")
    assert ok_a_only.sum() <= 0.05 * (a["status"] == "ok").sum(), name


def test_the_branch_sign_flips_where_the_delta_arm_is_stretched():
    clm = pm_dhj.load(MECHANISMS["delta"].urdf)
    problem = PoseClosure(clm)
    assert np.all(problem.mode.home_signs == 1)
    closed = MECHANISMS["delta"].closed_form()
    poses = np.tile(closed.home_pose, (5, 1))
    poses[:, 2] += np.linspace(-0.05, 0.05, 5)
    solution = problem.solve(poses, np.tile(clm.q_home, (5, 1)))
    assert solution.converged.all()
    keep, limb = same_mode(problem.branch_signs(solution), problem.mode.home_signs)
    assert keep.all() and not limb.any()
    flipped = solution.joint_jacobian.copy()
    flipped[:, :, problem.mode.actuated_v[0]] *= -1  # limb 1's actuated twist reversed
    signs = branch_signs(
        problem.mode,
        flipped,
        lambda j: (
            solution.rotations[:, problem.joints.index(j)],
            solution.translations[:, problem.joints.index(j)],
        ),
    )
    keep, limb = same_mode(signs, problem.mode.home_signs)
    assert not keep.any() and np.all(limb == 1)
