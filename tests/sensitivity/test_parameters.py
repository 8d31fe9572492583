"""The 2PUS-2PRS's own parameters ``ra``, ``rb``, ``l``: the chain rule through the joint
origins and loop / point placements, against five-point differences of the model regenerated
by pm_dhj.model.generator with the parameter moved (m and mm)."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest

import pm_dhj
from pm_dhj.core.errors import InputError
from pm_dhj.differentiation import sensitivity, workspace_gradient
from pm_dhj.engines.analytic.pm_2pus_2prs import Pm2PUS2PRS
from pm_dhj.model.registry import MECHANISMS
from tests.sensitivity.fd import five_point, indices_at_pose, with_origin

PAPER = {"ra": Pm2PUS2PRS.ra, "rb": Pm2PUS2PRS.rb, "l": Pm2PUS2PRS.l}
KEYS = ("cond_Jdh", "lci_Jdh", "cond_fro_Jdh", "manipulability_Jdh", "lti")
RTOL = 1e-6
POSES = ([0.0, 0.03, 0.15, 0.12, -0.08, 0.0], [0.0, -0.02, 0.16, -0.1, 0.06, 0.0])


def _regenerated(unit, **change):
    """The generated 2PUS-2PRS (``pm-dhj model 2pus-2prs``) with ``change`` (m), loaded."""
    from pm_dhj.model.generator import pm_2pus_2prs_urdf

    values = dict(PAPER, **change)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "pm_2pus_2prs.urdf"
        path.write_text(pm_2pus_2prs_urdf(**values))
        return pm_dhj.load(path, length_unit=unit)


@pytest.mark.parametrize("unit", ["m", "mm"])
def test_own_parameters_match_finite_differences_of_the_regenerated_model(unit):
    s = 1000.0 if unit == "mm" else 1.0
    model = _regenerated(unit)
    for pose in POSES:
        pose = np.array(pose) * [s, s, s, 1, 1, 1]
        sv = sensitivity(model, pose=pose, wrt=list(PAPER))
        assert sv.lengths == (True, True, True)
        for name, value in PAPER.items():
            fd = five_point(lambda d: indices_at_pose(_regenerated(unit, **{name: value + d}),
                                                      pose), 1e-5 * value)
            for key in KEYS:
                got, want = sv.of(key, name), float(fd[key]) / s  # per m -> per model unit
                assert np.isfinite(got) and abs(got - want) <= RTOL * abs(want), (key, name)


def test_bundled_model_is_the_generated_one():
    """pm_dhj.load('2pus-2prs') (the committed URDF) gives the same derivatives."""
    pose = np.array(POSES[0])
    a = sensitivity(pm_dhj.load("2pus-2prs"), pose=pose, wrt=list(PAPER))
    b = sensitivity(_regenerated("m"), pose=pose, wrt=list(PAPER))
    for key in KEYS:
        np.testing.assert_allclose(a.gradient[key], b.gradient[key], rtol=1e-7)


def test_workspace_gradient_of_own_parameters():
    """GCI's gradient with respect to ``l`` against five-point differences of GCI over the same
    grid on the regenerated model."""
    poses = np.array(POSES)
    wg = workspace_gradient(pm_dhj.load("2pus-2prs"), poses, ["l"])

    def gci(d):
        ev = pm_dhj.evaluate(_regenerated("m", l=PAPER["l"] + d), poses)
        assert (np.asarray(ev.status) == "ok").all()
        return {"gci": np.mean(ev.lci_Jdh), "gti": np.mean(ev.lti)}

    fd = five_point(gci, 1e-5 * PAPER["l"])
    assert abs(wg.d_gci[0] - fd["gci"]) <= RTOL * abs(fd["gci"])
    assert abs(wg.d_gti[0] - fd["gti"]) <= RTOL * abs(fd["gti"])


def test_a_model_that_is_no_2pus_2prs_is_told_so():
    pose = pm_dhj.load("3-prs").home_pose
    with pytest.raises(InputError, match=r"wrt='ra': .*2PUS-2PRS's own parameters") as info:
        sensitivity(pm_dhj.load("3-prs"), pose=pose, wrt=["ra"])
    assert info.value.param == "wrt"


def test_a_geometry_no_single_rb_describes_is_told_so():
    """slider_1 moved out alone: the four sliders are no longer at one base radius."""
    model = with_origin(MECHANISMS["2pus-2prs"].urdf, "slider_1", "xyz", 0, 0.01, "m")
    with pytest.raises(InputError, match="differ"):
        sensitivity(model, pose=np.array(POSES[0]), wrt=["rb"])
    assert np.isfinite(sensitivity(model, pose=np.array(POSES[0]), wrt=["ra"]).of("cond_Jdh",
                                                                                  "ra"))
