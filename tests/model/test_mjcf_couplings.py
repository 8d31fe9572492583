"""MuJoCo joint couplings and tendon actuators (issue 29, item 9).

``tests/data/mjcf/coupled_gripper.xml`` (ours) is written as the Robotiq 2F-85 is: two
four-bars closed by ``<connect>``, the drivers coupled by ``<equality><joint polycoef>``, the
only actuator on the fixed tendon ``split``. Checked against MuJoCo (its constraint rows
``efc_pos`` vanish at our closed configurations, its body placements equal ours) and
``J_dh`` against central finite differences of the closed loops.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import pm_dhj
from pm_dhj.core.errors import ModelError
from tests.helpers import jdh_by_differences

mujoco = pytest.importorskip("mujoco")

GRIPPER = Path(__file__).parents[1] / "data" / "mjcf" / "coupled_gripper.xml"
FOREIGN = Path(__file__).resolve().parents[2] / ".." / "shared" / "foreign_models"


def variant(tmp_path, old, new, name="gripper.xml"):
    text = GRIPPER.read_text()
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new))
    return path




def mujoco_at(path, engine, q):
    """MuJoCo's model and data of ``path`` at our configuration ``q`` (joints by name)."""
    mj = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(mj)
    for j in range(1, engine.model.njoints):
        name = engine.model.names[j]
        data.qpos[mj.jnt_qposadr[mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_JOINT, name)]] = q[
            engine.model.joints[j].idx_q
        ]
    mujoco.mj_forward(mj, data)
    return mj, data


def equality_violation(mj, data):
    rows = data.efc_type[: data.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY
    return np.abs(data.efc_pos[: data.nefc][rows]), int(rows.sum())


def test_tendon_actuator_is_one_coordinate_and_jdh_matches_differences():
    engine = pm_dhj.load(GRIPPER)
    assert engine.actuated == ("right_driver_joint",)
    assert [lp.kind for lp in engine.loops] == ["spherical", "spherical", "coupling"]
    q_a = engine.q_home[engine.actuated_idx_q] + 0.15
    at = pm_dhj.query(engine, actuated=q_a)
    assert at.status == "ok", at.problem
    fd = jdh_by_differences(engine, q_a, np.asarray(at.S))
    assert np.abs(at.Jdh - fd).max() <= 1e-7 * np.abs(at.Jdh).max()
    # the same in mm
    milli = pm_dhj.load(GRIPPER, "mm")
    assert pm_dhj.query(milli, actuated=q_a).cond_Jdh == pytest.approx(at.cond_Jdh, rel=1e-9)


@pytest.mark.parametrize(
    "polycoef, ref", [("0 1 0 0 0", 0.0), ("0.05 1 0 0 0", 0.0), ("-0.02 1 0 0 0", 0.07)]
)
def test_closed_configurations_satisfy_mujocos_equalities(tmp_path, polycoef, ref):
    """MuJoCo's polynomial is in offsets from qpos0: q_r - 0 = c0 + (q_l - ref)."""
    path = variant(tmp_path, 'polycoef="0 1 0 0 0"', f'polycoef="{polycoef}"')
    path.write_text(
        path.read_text().replace(
            '<joint name="left_driver_joint"/>', f'<joint name="left_driver_joint" ref="{ref}"/>'
        )
    )
    engine = pm_dhj.load(path)
    model = engine.model
    right, left = (model.joints[model.getJointId(n)].idx_q for n in
                   ("right_driver_joint", "left_driver_joint"))
    c0 = float(polycoef.split()[0]) - ref
    for delta in (0.0, 0.1, -0.2):
        q = engine.configuration_at_actuators(engine.q_home[engine.actuated_idx_q] + delta)
        assert q[right] - q[left] == pytest.approx(c0, abs=1e-9)
        mj, data = mujoco_at(path, engine, q)
        violation, rows = equality_violation(mj, data)
        assert rows == 3 + 3 + 1
        assert violation.max() <= 1e-9 * engine.size
        ours = model.createData()
        pin.framesForwardKinematics(model, ours, q)
        for b in range(1, mj.nbody):
            name = mujoco.mj_id2name(mj, mujoco.mjtObj.mjOBJ_BODY, b)
            frame = ours.oMf[model.getFrameId(name, pin.FrameType.BODY)]
            assert np.allclose(frame.translation, data.xpos[b], rtol=0, atol=1e-9 * engine.size)
            assert np.allclose(frame.rotation, data.xmat[b].reshape(3, 3), rtol=0, atol=1e-9)


def test_nonlinear_coupling_is_refused_by_name(tmp_path):
    path = variant(tmp_path, 'polycoef="0 1 0 0 0"', 'polycoef="0 1 0.3 0 0"')
    with pytest.raises(ModelError, match="'drivers' is nonlinear") as info:
        pm_dhj.load(path)
    assert "\n" not in str(info.value)


def test_unnamed_nonlinear_coupling_names_its_joints(tmp_path):
    path = variant(tmp_path, 'name="drivers" joint1', 'joint1')
    path.write_text(path.read_text().replace('polycoef="0 1 0 0 0"', 'polycoef="0 1 0 0 1"'))
    with pytest.raises(ModelError, match="'right_driver_joint' and 'left_driver_joint'"):
        pm_dhj.load(path)


def test_spatial_tendon_actuator_is_refused(tmp_path):
    spatial = (
        '<spatial name="split"><site site="right_tip"/><site site="right_tip"/></spatial>'
    )
    text = GRIPPER.read_text()
    start, end = text.index("<fixed"), text.index("</fixed>") + len("</fixed>")
    path = tmp_path / "spatial.xml"
    path.write_text(text[:start] + spatial + text[end:])
    with pytest.raises(ModelError, match="'fingers' drives tendon 'split', a spatial tendon"):
        pm_dhj.load(path)


def test_tendon_that_is_no_joint_rate_is_refused(tmp_path):
    path = variant(tmp_path, 'coef="0.5"', 'coef="1"')
    with pytest.raises(ModelError, match="split.*couplings do not make one joint's rate"):
        pm_dhj.load(path)


def test_named_actuator_overrides_the_tendon(tmp_path):
    path = variant(
        tmp_path,
        "<custom>",
        '<custom><text name="pm:actuated" data="left_driver_joint"/>',
    )
    assert pm_dhj.load(path).actuated == ("left_driver_joint",)


def test_coupling_with_a_locked_joint_is_left_out_with_one_warning(tmp_path):
    path = variant(
        tmp_path,
        "<custom>",
        '<custom><text name="pm:locked" data="left_driver_joint left_coupler_joint '
        'left_follower_joint"/><text name="pm:actuated" data="right_driver_joint"/>',
    )
    engine = pm_dhj.load(path)
    about = [w for w in engine.warnings if "drivers" in w]
    assert len(about) == 1 and "locked joint left_driver_joint" in about[0], engine.warnings
    assert all(lp.kind != "coupling" for lp in engine.loops)


def robotiq(name):
    path = FOREIGN / "robotiq_2f85_mjcf" / name
    if not path.is_file():
        pytest.skip("no ../shared/foreign_models")
    return path


def test_published_2f85_with_our_task_gives_jdh():
    engine = pm_dhj.load(robotiq("2f85.xml"))
    assert any("left_driver_joint" in w and "coupling" in w for w in engine.warnings)
    q_a = engine.q_home[engine.actuated_idx_q] + 0.1
    at = pm_dhj.query(engine, actuated=q_a)
    assert at.status == "ok"
    fd = jdh_by_differences(engine, q_a, np.asarray(at.S))
    assert np.abs(at.Jdh - fd).max() <= 1e-7 * np.abs(at.Jdh).max()
