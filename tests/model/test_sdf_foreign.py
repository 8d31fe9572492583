"""SDF files written by others (``../shared/foreign_models``, skipped where absent), checked
against references that share no code with pm_dhj:

* every link pose, joint pose and joint axis of the Pinocchio model our reader builds, in the
  model frame at the file's zero configuration, against libsdformat 12.3's reading of the
  same file (``*.sdfdump.json`` beside it);
* ``J_a`` and ``J_dh`` at a pose inside the workspace against central finite differences of
  the closed loops (the forward closure, placements only).
"""

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from lxml import etree

import pm_dhj
from pm_dhj.formats.sdf import read_sdf
from pm_dhj.formats.sdf_file import parse_pose
from tests.model.test_conformance import check_engine, platform_twist_fd

FOREIGN = Path(__file__).resolve().parents[2] / ".." / "shared" / "foreign_models"
SDFS = {
    "delta_rss_sdf": "model_orig.sdf",
    "stewart_rss_sdf": "model_orig.sdf",
    "stewart_ups_sdf": "model_orig.sdf",
    "cassie_sdf_erd": "cassie_v2.sdf",
}
DUMP_TOL = 1e-9
"""Relative to the model's size (positions) and to 1 (rotations, unit axes)."""


def _sdf(name):
    path = FOREIGN / name / SDFS[name]
    if not path.is_file():
        pytest.skip(f"{path} is absent (the shared foreign models are not here)")
    return path


def _task(path):
    found = sorted(path.parent.glob("*.pm.yaml"))
    return found[0] if found else None


def _se3(values):
    """An SE3 of the dump's ``[x, y, z, qx, qy, qz, qw]``."""
    x, y, z, qx, qy, qz, qw = values
    return pin.SE3(pin.Quaternion(qw, qx, qy, qz).normalized().matrix(), np.array([x, y, z]))


def resolved_in_model_frame(path):
    """What our reader built, in the model frame at q = 0: ``links`` and ``joints`` (name ->
    SE3) and ``axes`` (name -> [unit axis of each of its DoFs]), from the Pinocchio model's
    own kinematics (joint Jacobians), not from the reader's internals."""
    sdf = read_sdf(path)
    model, data = sdf.model, sdf.model.createData()
    q = pin.neutral(model)
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    model_pose, _ = parse_pose(path, etree.parse(str(path)).getroot().find("model/pose"))
    to_model = model_pose.inverse()
    links, joints, axes = {}, {}, {}
    for frame in model.frames:
        fid = model.getFrameId(frame.name)
        if frame.type == pin.FrameType.BODY:
            links[frame.name] = to_model * data.oMf[fid]
        elif frame.type == pin.FrameType.FIXED_JOINT:
            joints[frame.name] = to_model * data.oMf[fid]
    for jid in range(1, model.njoints):
        name = model.names[jid]
        joints[name] = to_model * data.oMi[jid]
        if model.joints[jid].nv != 1:
            continue
        column = pin.getJointJacobian(model, data, jid, pin.ReferenceFrame.WORLD)[
            :, model.joints[jid].idx_v
        ]
        prismatic = np.linalg.norm(column[3:]) < 1e-12
        axis = to_model.rotation @ (column[:3] if prismatic else column[3:])
        owner = name.removesuffix(".axis2")
        axes.setdefault(owner, []).append(axis / np.linalg.norm(axis))
    for cm in sdf.constraint_models:  # a ball joint closing a loop: its anchor
        if cm.name not in joints:
            joints[cm.name] = to_model * data.oMi[cm.joint1_id] * cm.joint1_placement
    return links, joints, axes


def dump_deviation(path):
    """The largest deviation of our reading from libsdformat's (relative, see DUMP_TOL)."""
    dump_path = path.with_suffix(".sdfdump.json")
    if not dump_path.is_file():
        pytest.skip(f"{dump_path} is absent")
    dump = json.loads(dump_path.read_text())
    links, joints, axes = resolved_in_model_frame(path)
    size = max(np.linalg.norm(v[:3]) for v in dump["links"].values())
    assert set(links) == set(dump["links"]), path

    def pose_error(ours, values):
        ref = _se3(values)
        return max(
            np.abs(ours.translation - ref.translation).max() / size,
            np.abs(ours.rotation - ref.rotation).max(),
        )

    worst = max(pose_error(links[name], values) for name, values in dump["links"].items())
    for joint in dump["joints"]:
        name = joint["name"]
        worst = max(worst, pose_error(joints[name], joint["pose"]))
        if joint["type"] in ("revolute", "prismatic", "continuous", "universal", "revolute2"):
            worst = max(worst, np.abs(axes[name][0] - np.array(joint["axis"])).max())
            if "axis2" in joint:
                worst = max(worst, np.abs(axes[name][1] - np.array(joint["axis2"])).max())
    return worst


@pytest.mark.parametrize("name", ["delta_rss_sdf", "stewart_rss_sdf", "cassie_sdf_erd"])
def test_link_poses_and_joint_axes_are_libsdformats(name):
    assert dump_deviation(_sdf(name)) < DUMP_TOL


def _fd_relative_error(engine, result):
    """max |J - J_fd| / max |J| of J_a and of J_dh = S V_p J_a at the result's actuators."""
    q_a = np.asarray(result.q, dtype=float)
    fd = platform_twist_fd(engine, q_a)
    ja_error = np.abs(result.Ja - fd).max() / np.abs(result.Ja).max()
    jdh_fd = result.S @ result.Vp @ fd
    jdh_error = np.abs(result.Jdh - jdh_fd).max() / np.abs(result.Jdh).max()
    return max(ja_error, jdh_error)


def _same_in_mm(path, pose, result):
    """The same pose in mm: the same cond(J_dh) and status; and the pose's q given back (as
    ``--q``) gives the same pose and cond(J_dh)."""
    engine = pm_dhj.load(path, task=_task(path))
    back = pm_dhj.query(engine, actuated=result.q)
    assert np.allclose(back.pose, result.pose, rtol=0, atol=1e-9 * engine.size)
    assert back.cond_Jdh == pytest.approx(result.cond_Jdh, rel=1e-7)
    milli = pm_dhj.load(path, length_unit="mm", task=_task(path))
    scaled = {k: v * 1000 if k in "xyz" else v for k, v in pose.items()}
    other = pm_dhj.query(milli, pose=scaled)
    assert other.status == result.status
    assert other.cond_Jdh == pytest.approx(result.cond_Jdh, rel=1e-7)


def test_delta_sdf_14_axes_in_the_model_frame_give_the_checked_jdh():
    """SDF 1.4: the axes are in the model frame (the joint-frame reading gave 6.652, limit)."""
    path = _sdf("delta_rss_sdf")
    engine = pm_dhj.load(path, task=_task(path))
    result = pm_dhj.query(engine, pose={"x": 0.01, "y": -0.005, "z": 0.245})
    assert result.status == "ok"
    assert result.cond_Jdh == pytest.approx(1.9475, abs=5e-5)
    assert np.allclose(result.q, [0.020, 0.122, 0.027], atol=1e-3)
    assert _fd_relative_error(engine, result) < 1e-6
    _same_in_mm(path, {"x": 0.01, "y": -0.005, "z": 0.245}, result)


@pytest.mark.parametrize(
    "name, pose",
    [
        (
            "stewart_rss_sdf",
            {"x": 0.01, "y": -0.005, "z": 0.39, "rx": 0.05, "ry": -0.03, "rz": 0.02},
        ),
        ("stewart_ups_sdf", {"x": 0.05, "y": -0.03, "z": 2.2, "rx": 0.05, "ry": -0.04, "rz": 0.03}),
    ],
)
def test_stewart_sdfs_close_and_match_finite_differences(name, pose):
    """stewart_rss (SDF 1.4, 6-RSS) closed only with model-frame axes; stewart_ups (SDF 1.5,
    6-UPS) has revolute2 joints."""
    path = _sdf(name)
    engine = pm_dhj.load(path, task=_task(path))
    result = pm_dhj.query(engine, pose=pose)
    assert result.status == "ok", result.problem
    assert np.isfinite(result.cond_Jdh)
    assert _fd_relative_error(engine, result) < 1e-6
    _same_in_mm(path, pose, result)


def test_cassie_sdf_foot_matches_finite_differences():
    path = _sdf("cassie_sdf_erd")
    assert check_engine(path, _task(path)) < 1e-6
