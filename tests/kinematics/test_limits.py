"""Joint limits and cones: a pose that closes outside them gets the status ``limit`` with the joint
and the value, alike in m and mm, in queries, sweeps and their CSV; ``limits=False`` ignores
them; each cone is checked against an angle computed here from Pinocchio's placements."""

import csv

import numpy as np
import pinocchio as pin
import pytest

import pm_dhj
from pm_dhj.model import MECHANISMS
from pm_dhj.reports.sweep_report import summarize
from tests.helpers import DATA

RPR = DATA / "planar" / "pm_3rpr.urdf"
MM = np.array([1e3, 1e3, 1e3, 1, 1, 1])


@pytest.fixture(scope="module")
def tight(tmp_path_factory):
    """The 3-RPR with the stroke of leg 1 cut to [0.3, 0.38] m (home 0.370 m)."""
    text = RPR.read_text()
    old = '<joint name="p_1" type="prismatic">'
    start = text.index(old)
    end = text.index("</joint>", start)
    limit = text.index("<limit", start, end)
    stop = text.index("/>", limit) + 2
    text = text[:limit] + '<limit lower="0.3" upper="0.38" effort="1" velocity="1"/>' + text[stop:]
    path = tmp_path_factory.mktemp("limits") / "tight.urdf"
    path.write_text(text)
    return path


def _leg_1(clm, q):
    return q[clm.model.joints[clm.model.getJointId("p_1")].idx_q]


@pytest.mark.parametrize("unit", ["m", "mm"])
def test_a_pose_beyond_a_stroke_is_limit_with_the_joint_and_value(tight, unit):
    clm = pm_dhj.load(tight, unit)
    scale = MM if unit == "mm" else np.ones(6)
    poses = np.zeros((21, 6))
    poses[:, 0] = np.linspace(-0.06, 0.06, 21)
    ev = pm_dhj.evaluate(clm, poses * scale, "x@1; y@2; x@3")
    leg = np.array([_leg_1(clm, q) for q in ev.state.configurations]) / scale[0]
    outside = (leg < 0.3) | (leg > 0.38)
    assert 0 < outside.sum() < 21  # the line crosses the limit
    assert np.array_equal(ev.status == "limit", outside)
    problem = ev.problems[int(np.argmax(outside))]
    assert "joint p_1 =" in problem and f"{unit} is outside its limits" in problem
    free = pm_dhj.evaluate(clm, poses * scale, "x@1; y@2; x@3", limits=False)
    assert np.all(free.status == "ok") and np.allclose(free.cond_Jdh, ev.cond_Jdh)


def test_sweep_marks_limit_poses_in_the_csv_and_summary(tight, tmp_path):
    result = pm_dhj.sweep(
        tight, {"x": np.linspace(-0.06, 0.06, 9), "y": [0.0], "rz": [0.0]}, progress=False
    )
    for unit in ("m", "mm"):
        status = result.data[unit]["status"]
        assert (status == "limit").any() and (status == "ok").any()
    assert np.array_equal(result.data["m"]["status"], result.data["mm"]["status"])
    result.to_csv(tmp_path / "sweep.csv")
    with open(tmp_path / "sweep.csv") as fh:
        rows = list(csv.DictReader(fh))
    limited = [r for r in rows if r["status"] == "limit"]
    assert limited and all("p_1" in r["problem"] for r in limited)
    summary = summarize(result)
    assert summary["per_unit"]["m"]["share_limit"] > 0


def test_a_cone_of_a_spherical_joint_is_checked_on_the_solved_placements(tmp_path):
    source = MECHANISMS["2pus-2prs"].urdf.read_text()
    cone = (
        '<pm:cone name="s1" link1="rod_1" along="0 0 1" link2="platform" axis="0 0 1" '
        'half_angle="32deg"/>'
    )
    path = tmp_path / "cone.urdf"
    path.write_text(source.replace("<pm:point ", cone + "\n    <pm:point ", 1))
    clm = pm_dhj.load(path)
    rng = np.random.default_rng(3)
    poses = np.zeros((40, 6))
    poses[:, 1] = rng.uniform(0.005, 0.03, 40)
    poses[:, 2] = 0.15
    poses[:, 3:5] = rng.uniform(-0.6, 0.6, (40, 2))
    ev = pm_dhj.evaluate(clm, poses)
    data = clm.model.createData()
    rod, plate = (clm.model.getFrameId(n, pin.FrameType.BODY) for n in ("rod_1", "platform"))
    angles = []
    for q in ev.state.configurations:
        pin.framesForwardKinematics(clm.model, data, q)
        a, b = data.oMf[rod].rotation[:, 2], data.oMf[plate].rotation[:, 2]
        angles.append(np.degrees(np.arccos(np.clip(a @ b, -1, 1))))
    angles = np.array(angles)
    assert (angles > 32).any() and (angles < 32).any()
    assert np.array_equal(ev.status == "limit", angles > 32)
    assert any("cone s1" in p and "half-angle 32 deg" in p for p in ev.problems)


def test_bad_cones_are_model_errors(tmp_path):
    source = MECHANISMS["2pus-2prs"].urdf.read_text()
    for attrs, words in [
        ('link1="rod_1" link2="platform" half_angle="200deg"', "half_angle='200deg'"),
        ('link1="rod_1" link2="ghost" half_angle="30deg"', "'ghost'"),
        ('link1="rod_1" link2="platform" axis="0 0 0" half_angle="0.5"', "zero vector"),
    ]:
        path = tmp_path / "bad.urdf"
        text = source.replace("<pm:point ", f'<pm:cone name="c" {attrs}/>\n    <pm:point ', 1)
        path.write_text(text)
        with pytest.raises(pm_dhj.ModelError, match=words):
            pm_dhj.load(path)
