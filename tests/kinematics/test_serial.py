"""Serial arms of example-robot-data: J and J_dh against Pinocchio and finite differences."""

import numpy as np
import pinocchio as pin
import pytest

from pm_dhj.core.errors import InputError, ModelError, SelectionError
from pm_dhj.core.spatial import skew
from pm_dhj.dhj.arm import evaluate_arm, query_arm
from pm_dhj.formats.robots import available_robots, load_robot
from pm_dhj.model import load

Q_UR5 = np.array([0.1, -1.2, 1.0, -0.5, 0.3, 0.2])
POINTS = {"p1": (0.1, 0, 0), "p2": (0, 0.1, 0), "p3": (0, 0, 0.1)}
SELECTION = "x@1; y@1; z@1; y@2; z@2; x@3"


@pytest.fixture(scope="module")
def ur5():
    return load_robot("erd:ur5", frame="tool0", points=POINTS)


def _world_points(arm, q):
    """World positions of the arm's points at ``q`` (an independent forward kinematics)."""
    model = pin.buildModelFromUrdf(str(arm.urdf))
    data = model.createData()
    full = arm.full_reference.copy()
    for name, value in zip(arm.joint_names, q):
        full[model.joints[model.getJointId(name)].idx_q] = value
    pin.framesForwardKinematics(model, data, full)
    placement = data.oMf[model.getFrameId(arm.frame)]
    return placement.translation + arm.points_in_frame @ placement.rotation.T, placement


def test_J_is_pinocchios_frame_jacobian_and_Jdh_is_S_Vp_J_by_hand(ur5):
    ev = evaluate_arm(ur5, Q_UR5[None], SELECTION)
    model = ur5.model
    data = model.createData()
    jac = pin.computeFrameJacobian(
        model, data, Q_UR5, ur5.frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    )
    assert np.allclose(ev.Ja[0], jac, atol=1e-14)
    world, placement = _world_points(ur5, Q_UR5)
    offsets = world - placement.translation
    vp = np.vstack([np.hstack([np.eye(3), -skew(a)]) for a in offsets])
    rows = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 0)]  # the selection, by hand
    by_hand = np.array([vp[3 * p + c] @ jac for p, c in rows])
    assert np.allclose(ev.Jdh[0], by_hand, atol=1e-13)


def test_Jdh_rows_are_finite_differences_of_the_points(ur5):
    ev = evaluate_arm(ur5, Q_UR5[None], SELECTION)
    h = 1e-6
    numeric = np.zeros((9, 6))
    for k in range(6):
        step = np.zeros(6)
        step[k] = h
        plus, _ = _world_points(ur5, Q_UR5 + step)
        minus, _ = _world_points(ur5, Q_UR5 - step)
        numeric[:, k] = ((plus - minus) / (2 * h)).ravel()
    picked = numeric[[0, 1, 2, 4, 5, 6]]
    assert np.allclose(ev.Jdh[0], picked, rtol=0, atol=1e-8 * np.abs(picked).max())


def test_unit_changes_cond_J_but_not_cond_Jdh(ur5):
    m = query_arm(ur5, Q_UR5, SELECTION)
    mm = query_arm(ur5.in_unit("mm"), Q_UR5, SELECTION)
    assert np.isclose(mm["cond_Jdh"], m["cond_Jdh"], rtol=1e-10)
    assert np.allclose(mm["Jdh"], 1000 * m["Jdh"], rtol=1e-12, atol=1e-9)
    assert m["cond_J_by_unit"] == mm["cond_J_by_unit"]
    assert mm["cond_J"] / m["cond_J"] > 100
    assert mm["cond_J"] == mm["cond_J_by_unit"]["mm"]


def test_panda_is_redundant_6x7_and_z1_locks_its_gripper():
    panda = load_robot("erd:panda")
    assert panda.n_joints == 7 and panda.frame == "panda_hand_tcp"
    r = query_arm(panda, panda.q_reference)
    assert np.array(r["Jdh"]).shape == (6, 7) and len(r["singular_values_Jdh"]) == 6
    sv = np.linalg.svd(np.array(r["Jdh"]), compute_uv=False)
    assert np.isclose(r["cond_Jdh"], sv[0] / sv[-1], rtol=1e-12)
    z1 = load_robot("erd:z1")
    assert z1.joint_names == tuple(f"joint{k}" for k in range(1, 7))


def test_arm_status_is_singular_at_a_stretched_elbow(ur5):
    q = Q_UR5.copy()
    q[2] = 0.0  # elbow straight: the wrist centre cannot move along the arm
    ev = evaluate_arm(ur5, q[None], SELECTION)
    ev_mm = evaluate_arm(ur5.in_unit("mm"), q[None], SELECTION)
    assert ev.status[0] == ev_mm.status[0] == "singular"


def test_bad_arm_inputs_are_one_line_errors(ur5):
    with pytest.raises(InputError, match="known: .*ur5"):
        load("erd:no_such_robot")
    with pytest.raises(ModelError, match="'nope'.*tool0"):
        load_robot("erd:ur5", frame="nope")
    with pytest.raises(InputError, match="points=: p1"):
        load_robot("erd:ur5", points={"p1": (1.0, np.nan, 0.0), "p2": (0, 0, 0)})
    with pytest.raises(InputError, match="6 joints: shoulder_pan_joint"):
        evaluate_arm(ur5, np.zeros((1, 5)))
    with pytest.raises(InputError, match="'elbow_joint'"):
        evaluate_arm(ur5, np.array([[0, 0, np.inf, 0, 0, 0]]))
    with pytest.raises(SelectionError):
        query_arm(ur5, Q_UR5, "x@1; x@2; x@3; y@1; y@2; y@3")


def test_the_api_loads_arms_by_name_and_lists_them():
    assert {"ur5", "panda", "z1"} <= set(available_robots())
    arm = load("erd:ur5", length_unit="mm", frame="tool0")
    assert arm.length_unit == "mm" and arm.n_joints == 6
    assert arm.recipe()("m").length_unit == "m"
