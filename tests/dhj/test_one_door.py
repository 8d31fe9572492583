"""The one door (issue 31): every engine answers ``evaluate(Poses | Actuators)`` and declares its
capabilities; dhj reads them and never asks which engine it has."""

import ast
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from pm_dhj.core.errors import InputError, ModelError
from pm_dhj.core.spatial import skew
from pm_dhj.dhj.api import evaluate, evaluate_arm, query, query_arm
from pm_dhj.dhj.selection import compile_selection
from pm_dhj.engines.analytic import Pm2PUS2PRS, Pm3RPS
from pm_dhj.engines.protocol import Actuators, Capabilities, Poses, as_inputs, capabilities_of
from pm_dhj.formats.robots import load_robot

ROOT = Path(__file__).resolve().parents[2]
POSES = np.array([[0.0, 0.01, 0.15, 0.05, -0.04, 0.0], [0.0, -0.02, 0.16, -0.03, 0.06, 0.0]])
Q_UR5 = np.array([0.1, -1.2, 1.0, -0.5, 0.3, 0.2])
UR5_POINTS = {"p1": (0.1, 0, 0), "p2": (0, 0.1, 0), "p3": (0, 0, 0.1)}
UR5_SELECTION = "x@1; y@1; z@1; y@2; z@2; x@3"


def _vp(points):
    """``V_p`` (3m, 6) of point offsets (m, 3), by hand: ``v_i = v - a_i x w``."""
    return np.vstack([np.hstack([np.eye(3), -skew(a)]) for a in points])


@pytest.fixture(scope="module")
def ur5():
    return load_robot("erd:ur5", frame="tool0", points=UR5_POINTS)


@pytest.mark.parametrize("cls", [Pm2PUS2PRS, Pm3RPS])
def test_a_closed_form_answers_poses_from_its_own_formulas(cls):
    engine = cls()
    poses = POSES if cls is Pm2PUS2PRS else POSES[:, [0, 1, 2, 3, 4, 5]] * [0, 0, 1, 1, 1, 0]
    ev = evaluate(engine, Poses(poses))
    ik = engine.inverse_kinematics(poses)  # the closed form's own formulas, outside the door
    gt = engine.inverse_jacobian_t(ik)
    f = engine.n_actuated
    assert np.allclose(ev.state.q, ik.q, rtol=1e-12, atol=0)
    assert np.allclose(ev.GT, gt, rtol=1e-12, atol=1e-12 * np.abs(gt).max())
    # J_a is G^T's right inverse on the actuation rows and annihilated by the constraint rows
    for i in range(len(poses)):
        product = gt[i] @ ev.Ja[i]
        expected = np.vstack([np.eye(f), np.zeros((6 - f, f))])
        assert np.allclose(product, expected, atol=1e-9 * np.abs(product).max())
        s = compile_selection(engine.default_selection, ik.offsets[i : i + 1], engine.motion)
        jdh = s.matrix[0] @ _vp(ik.offsets[i]) @ ev.Ja[i]  # seed eq. jdh, by hand
        assert np.allclose(ev.Jdh[i], jdh, rtol=1e-10, atol=1e-12 * np.abs(jdh).max())


def test_poses_a_bare_array_and_a_query_give_the_same_numbers():
    engine = Pm2PUS2PRS()
    by_type, bare = evaluate(engine, Poses(POSES)), evaluate(engine, POSES)
    one = query(engine, pose=POSES[0])
    assert np.array_equal(by_type.Jdh, bare.Jdh) and np.array_equal(by_type.status, bare.status)
    assert np.allclose(one.Jdh, by_type.Jdh[0], rtol=1e-13, atol=0)
    assert one.cond_Jdh == pytest.approx(float(by_type.cond_Jdh[0]), rel=1e-13)
    state = engine.evaluate(Poses(POSES))
    assert np.array_equal(state.inverse_jacobian_t, engine.evaluate(POSES).inverse_jacobian_t)


def test_a_closed_form_declares_what_it_takes_and_refuses_actuators():
    engine = Pm2PUS2PRS()
    caps = capabilities_of(engine)
    assert caps == engine.capabilities
    assert caps.inputs == frozenset({"poses"}) and caps.jacobian_source == "closed form"
    assert not caps.joint_space and isinstance(as_inputs(POSES, caps), Poses)
    with pytest.raises(InputError, match="no forward kinematics"):
        engine.evaluate(Actuators([[0.1, 0.1, 0.1, 0.1]]))
    with pytest.raises(InputError, match="no forward kinematics"):
        query(engine, actuated=[0.1, 0.1, 0.1, 0.1])
    with pytest.raises(InputError, match="near="):
        query(engine, actuated=[0.1, 0.1, 0.1, 0.1], near={"z": 0.15})


def test_a_serial_arm_answers_actuators_with_pinocchios_jacobian(ur5):
    caps = capabilities_of(ur5)
    assert caps.joint_space and caps.inputs == frozenset({"actuators"})
    assert isinstance(as_inputs(Q_UR5[None], caps), Actuators)
    data = ur5.model.createData()
    jac = pin.computeFrameJacobian(
        ur5.model, data, Q_UR5, ur5.frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    )
    ev = evaluate(ur5, Actuators(Q_UR5[None]), UR5_SELECTION)
    assert np.allclose(ev.Ja[0], jac, atol=1e-14)
    one = query(ur5, actuated=Q_UR5, selection=UR5_SELECTION)
    rows = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 0)]  # the selection, by hand
    vp = _vp(ev.state.points[0])
    by_hand = np.array([vp[3 * p + c] @ jac for p, c in rows])
    assert np.allclose(one.Jdh, by_hand, atol=1e-13)
    sv = np.linalg.svd(jac, compute_uv=False)
    assert one.cond_G == pytest.approx(sv.max() / sv.min(), rel=1e-10)  # cond(J), conventional
    # the deprecated names are the same door
    assert np.array_equal(evaluate_arm(ur5, Q_UR5[None], UR5_SELECTION).Jdh, ev.Jdh)
    record = query_arm(ur5, Q_UR5, UR5_SELECTION)
    assert record["cond_Jdh"] == pytest.approx(one.cond_Jdh, rel=1e-13)
    assert record["cond_J"] == pytest.approx(sv.max() / sv.min(), rel=1e-10)


def test_a_serial_arm_is_not_queried_by_poses(ur5):
    with pytest.raises(ModelError, match="motion joints"):
        evaluate(ur5, Poses(np.zeros((1, 6))))
    with pytest.raises(InputError, match="actuated="):
        query(ur5, pose=np.zeros(6))
    with pytest.raises(InputError, match="query takes one"):
        query(ur5, actuated=np.tile(Q_UR5, (2, 1)))


def test_an_engine_without_declared_capabilities_gets_the_defaults_whatever_it_has():
    class Bare:  # written to the protocol before it had capabilities: nothing is guessed
        motion = None
        joint_space = True
        configuration_at_actuators = None

    assert capabilities_of(Bare()) == Capabilities()
    assert capabilities_of(Bare()).inputs == frozenset({"poses"})


ASKING = {"getattr", "hasattr"}
CHECKED = [
    *sorted((ROOT / "pm_dhj" / "dhj").glob("*.py")),
    ROOT / "pm_dhj" / "study" / "joint_sweep.py",
    ROOT / "pm_dhj" / "differentiation" / "api.py",
]


def _asks(path):
    """``getattr``/``hasattr`` calls in a file (line, first argument's text)."""
    tree = ast.parse(path.read_text())
    return [
        (node.lineno, ast.unparse(node.args[0]) if node.args else "")
        for node in ast.walk(tree)
        if isinstance(node, ast.Call)
        and isinstance(node.func, ast.Name)
        and node.func.id in ASKING
    ]


@pytest.mark.parametrize("path", CHECKED, ids=lambda p: p.name)
def test_dhj_asks_nothing_of_an_engine(path):
    """dhj (and the studies that reach it) read declared capabilities; the one place that looks
    at an engine's attributes is engines.protocol.capabilities_of."""
    assert _asks(path) == [], f"{path.relative_to(ROOT)} asks an object what it is"


def test_the_scan_sees_a_question():
    sample = ROOT / "pm_dhj" / "engines" / "protocol.py"
    assert any("engine" in arg for _, arg in _asks(sample))
