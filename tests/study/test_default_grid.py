"""Default grids of the mechanism's own motion (issue 31): sweep and optimize vary the pose
coordinates the mechanism drives, not rx/ry for all; the 2PUS-2PRS keeps the paper's Table 1."""

import numpy as np
import pytest

import pm_dhj
from pm_dhj.cli import build_parser
from pm_dhj.cli.options import grid_from_args
from pm_dhj.core.conventions import POSE_COORDS
from pm_dhj.core.errors import InputError
from pm_dhj.core.units import parse_range
from pm_dhj.model.registry import MECHANISMS, make_engine, mechanism
from pm_dhj.study.families import design_family
from pm_dhj.study.grid import Grid, default_grid

OWN = {
    "2pus-2prs": {"z", "rx", "ry"},
    "2rus-2rrs": {"z", "rx", "ry"},
    "3-prs": {"z", "rx", "ry"},
    "3-rps": {"z", "rx", "ry"},
    "6-ups": {"z", "rx", "ry"},
    "3-rrr": {"x", "y", "rz"},
    "4-rrr": {"x", "y", "rz"},
    "delta": {"x", "y", "z"},
    "3-upu": {"x", "y", "z"},
}
"""The coordinates each default (sweep) grid varies, written from the mechanisms' motions."""


def _varied(grid):
    return {c for c, axis in zip(grid.coords, grid.axes) if len(axis) > 1}


@pytest.mark.parametrize("name", sorted(OWN))
def test_the_sweep_grid_varies_the_mechanisms_own_coordinates(name):
    grid = default_grid(name)
    assert _varied(grid) == OWN[name]
    independent = {POSE_COORDS[k] for k in mechanism(name).closed_form().motion.independent}
    assert _varied(grid) <= independent
    home = mechanism(name).closed_form().home_pose
    poses = grid.poses().reshape(-1, 6)
    for k, c in enumerate(POSE_COORDS):  # every grid is about the mechanism's home
        if c in OWN[name]:
            assert poses[:, k].min() < home[k] < poses[:, k].max() or c == "z", (name, c)
    # the same grid from the engine, in any unit, or the design family
    for unit in ("m", "mm"):
        other = default_grid(make_engine("analytic", unit, name))
        assert other.coords == grid.coords
        for a, b in zip(other.axes, grid.axes):
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-15)
    assert default_grid(design_family(name)).coords == grid.coords


@pytest.mark.parametrize("name", sorted(OWN))
def test_the_default_grids_are_mostly_reachable(name):
    for study in ("sweep", "design"):
        grid = default_grid(name, study=study)
        poses = grid.poses().reshape(-1, 6)[:: max(1, grid.size // 400)]
        ev = pm_dhj.evaluate(make_engine("analytic", "m", name), poses)
        assert (ev.status == "ok").mean() > 0.9, (name, study)


def test_the_2pus_2prs_keeps_the_papers_grids():
    for source in ("2pus-2prs", pm_dhj.load("2pus-2prs"), pm_dhj.load("2pus-2prs", "mm")):
        grid = default_grid(source)
        assert grid.coords == Grid().coords
        for a, b in zip(grid.axes, Grid().axes):
            assert np.array_equal(a, b)
    design = default_grid("2pus-2prs", study="design")
    angles = parse_range("-30deg:30deg:13", "angle")  # what optimize's flags defaulted to
    expected = ([0.0], [0.15], angles, angles)
    assert design.coords == ("y", "z", "rx", "ry")
    for a, b in zip(design.axes, expected):
        np.testing.assert_array_equal(a, b)


def test_sweep_without_a_grid_uses_the_own_grid():
    result = pm_dhj.sweep("3-upu", units=("m",), engine="analytic", progress=False)
    assert result.grid.coords == default_grid("3-upu").coords
    assert _varied(result.grid) == {"x", "y", "z"}
    assert (result.data["m"]["status"] == "ok").all()


def _optimize_args(*argv):
    return build_parser().parse_args(["optimize", *argv])


def test_optimize_without_workspace_flags_uses_the_design_grid():
    args = _optimize_args("--model", "delta")
    grid = grid_from_args(args, default=default_grid("delta", study="design"))
    assert _varied(grid) == {"x", "y", "z"} and grid.shape == (1, 3, 13, 13)
    # a flag given: today's rule (the others at home, rx/ry only where the motion drives them)
    home = mechanism("delta").closed_form().home_pose
    args = _optimize_args("--model", "delta", "--x", "-0.02:0.02:3")
    partial = grid_from_args(args, home, (0, 1, 2), default=default_grid("delta", study="design"))
    assert _varied(partial) == {"x"}
    # the 2PUS-2PRS: the same 13 x 13 rx, ry grid as before either way
    args = _optimize_args()
    pus = grid_from_args(args, default=default_grid("2pus-2prs", study="design"))
    home = mechanism("2pus-2prs").closed_form().home_pose
    old = grid_from_args(_optimize_args("--rx", "-30deg:30deg:13"), home)
    for a, b in zip(pus.axes, old.axes):
        np.testing.assert_array_equal(a, b)


def test_a_bad_source_or_study_is_an_input_error():
    with pytest.raises(InputError, match="no bundled mechanism"):
        default_grid("nope")
    with pytest.raises(InputError, match="study="):
        default_grid("delta", study="fine")
    with pytest.raises(InputError, match="no engine"):
        default_grid(3.0)
    assert set(OWN) == set(MECHANISMS)
