"""Continuous joints (Pinocchio's unbounded revolute, ``[cos θ, sin θ]`` inside) take and give
ONE angle everywhere: ``home_q``, ``<pm:home><pm:joint value=>``, ``actuated=`` / ``--q``,
the printed ``q``. A five-bar whose motors are ``continuous`` gives the numbers of the same
file with ``revolute`` motors, and ``J_dh`` matches central finite differences of its closed
loops. Revolute actuator values are printed on the turn that the next query accepts."""

import json
import shutil
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import pm_dhj
from pm_dhj.core.errors import ModelError
from pm_dhj.model.registry import MECHANISMS
from tests.helpers import DATA, GEPETTO, needs_gepetto, run_cli

FIVE_BAR = GEPETTO / "5bar_linkage"
TASK = DATA / "conformance" / "5bar_linkage.pm.yaml"


def _five_bar(tmp_path, kind, home_q=None):
    """The Gepetto five-bar with its motors ``kind`` (revolute or continuous), in a folder of
    its own (the Gepetto YAML beside it), with a task file (``home_q`` added)."""
    folder = tmp_path / kind
    folder.mkdir(exist_ok=True)
    text = (FIVE_BAR / "robot.urdf").read_text()
    for motor in ("mot1", "mot2"):
        text = text.replace(
            f'<joint name="{motor}" type="revolute">', f'<joint name="{motor}" type="{kind}">'
        )
    (folder / "robot.urdf").write_text(text)
    shutil.copy(FIVE_BAR / "robot.yaml", folder / "robot.yaml")
    task = TASK.read_text()
    if home_q is not None:
        task += "home_q: " + json.dumps(home_q) + "\n"
    (folder / "task.pm.yaml").write_text(task)
    return pm_dhj.load(folder / "robot.urdf", task=folder / "task.pm.yaml")


def _joint(engine, name):
    return engine.model.joints[engine.model.getJointId(name)]


@needs_gepetto
def test_a_continuous_motor_is_pinocchios_unbounded_joint(tmp_path):
    engine = _five_bar(tmp_path, "continuous")
    assert _joint(engine, "mot1").nq == 2 and _joint(engine, "mot1").nv == 1


@needs_gepetto
def test_continuous_motors_give_the_revolute_files_numbers(tmp_path):
    cont, rev = _five_bar(tmp_path, "continuous"), _five_bar(tmp_path, "revolute")
    q = pm_dhj.query(rev, pose={"y": 0.005, "z": rev.home_pose[2] + 0.005}).q
    a = pm_dhj.query(cont, actuated=q)
    b = pm_dhj.query(rev, actuated=q)
    assert np.allclose(a.q, q, atol=1e-9)  # one angle per continuous motor, as given
    assert a.cond_Jdh == pytest.approx(b.cond_Jdh, rel=1e-9)
    assert np.allclose(a.pose, b.pose, atol=1e-9 * rev.size)
    by_pose = pm_dhj.query(cont, pose={"y": a.pose[1], "z": a.pose[2]})
    assert np.allclose(by_pose.q, q, atol=1e-8) and by_pose.cond_Jdh == pytest.approx(
        a.cond_Jdh, rel=1e-7
    )


@needs_gepetto
def test_the_jacobian_of_continuous_motors_matches_finite_differences(tmp_path):
    """``J_dh`` rows (``y@(1,2); z@(1,2)``) are y, z of the mean of the effector's two points;
    central differences of the forward closure at the actuators, points placed by Pinocchio."""
    engine = _five_bar(tmp_path, "continuous")
    q0 = pm_dhj.query(engine, pose={"y": 0.005, "z": engine.home_pose[2]}).q
    result = pm_dhj.query(engine, actuated=q0)

    def point(qa):
        configuration = engine.configuration_at_actuators(qa)
        data = engine.model.createData()
        pin.framesForwardKinematics(engine.model, data, configuration)
        return np.mean(
            [data.oMf[f].act(p) for f, p in zip(engine.point_frames, engine.point_offsets)],
            axis=0,
        )

    h = 1e-6
    fd = np.column_stack([(point(q0 + h * e) - point(q0 - h * e)) / (2 * h) for e in np.eye(2)])[
        [1, 2]
    ]
    assert np.abs(result.Jdh - fd).max() <= 1e-6 * np.abs(fd).max()
    assert result.cond_Jdh == pytest.approx(np.linalg.cond(fd), rel=1e-6)


@needs_gepetto
def test_home_q_takes_one_angle_for_a_continuous_joint(tmp_path):
    """The same start angle gives the same assembled home as the revolute file's."""
    rev = _five_bar(tmp_path, "revolute", {"mot1": 0.2})
    cont = _five_bar(tmp_path, "continuous", {"mot1": 0.2})
    angle = float(rev.q_home[_joint(rev, "mot1").idx_q])
    idx = _joint(cont, "mot1").idx_q
    assert np.arctan2(cont.q_home[idx + 1], cont.q_home[idx]) == pytest.approx(angle, abs=1e-9)
    assert np.allclose(cont.home_pose, rev.home_pose, atol=1e-9 * rev.size)
    with pytest.raises(ModelError, match="continuous joint takes one finite angle"):
        _five_bar(tmp_path, "continuous", {"mot1": [1.0, 0.0]})


def test_the_pm_home_takes_one_angle_for_a_continuous_joint(tmp_path):
    """``<pm:home><pm:joint value=>`` of a continuous joint: one value, read as the angle."""
    text = (
        MECHANISMS["3-rrr"]
        .urdf.read_text()
        .replace('<joint name="a_1" type="revolute">', '<joint name="a_1" type="continuous">')
    )
    path = tmp_path / "rrr.urdf"
    path.write_text(text)
    engine = pm_dhj.load(path)
    plain = pm_dhj.load("3-rrr")
    joint = _joint(engine, "a_1")
    assert joint.nq == 2
    assert np.allclose(
        engine.q_home[engine.actuated_idx_q][1:], plain.q_home[plain.actuated_idx_q][1:]
    )
    pose = plain.home_pose + np.r_[0.01, 0.0, 0, 0, 0, 0]
    a, b = pm_dhj.query(engine, pose=pose), pm_dhj.query(plain, pose=pose)
    assert a.cond_Jdh == pytest.approx(b.cond_Jdh, rel=1e-9)
    assert np.allclose(a.q, b.q, atol=1e-9)


def test_revolute_actuators_are_printed_on_a_turn_within_their_limits():
    """The bundled Delta below its base: the pose solver's arm value was printed at -17.0 rad
    (and the pose was ``limit``); the same arm angle is printed within the arm's limits."""
    proc = run_cli("jacobian", "--model", "delta", "--pose", "x=20mm,y=10mm,z=-250mm", "--json")
    assert proc.returncode == 0, proc.stderr
    record = json.loads(proc.stdout)
    engine = pm_dhj.load("delta")
    for name, value in zip(engine.actuated, record["q"]):
        lim = next(lim for lim in engine.joint_limits if lim.name == name)
        assert lim.lower <= value <= lim.upper
    assert record["status"] == "ok"


SHARED = Path(__file__).resolve().parents[2] / ".." / "shared" / "foreign_models"


def test_the_minitaur_with_continuous_motors():
    """Bullet's Minitaur (continuous motors, a five-bar leg queried by its two motors): its
    ``<pm:home>`` of one angle per motor loads, and at the motors' (-π/2, -π/2) J_dh equals
    the file with revolute motors and central differences of the forward closure."""
    path = SHARED / "minitaur_urdf" / "robot.urdf"
    if not path.exists():
        pytest.skip("../shared/foreign_models is not here")
    engine = pm_dhj.load(path)
    q0 = np.array([-np.pi / 2, -np.pi / 2])
    result = pm_dhj.query(engine, actuated=q0)
    assert np.allclose(result.q, q0, atol=1e-12)

    def toe(qa):
        configuration = engine.configuration_at_actuators(qa)
        data = engine.model.createData()
        pin.framesForwardKinematics(engine.model, data, configuration)
        return data.oMf[engine.point_frames[0]].act(engine.point_offsets[0])

    h = 1e-5
    fd = np.column_stack([(toe(q0 + h * e) - toe(q0 - h * e)) / (2 * h) for e in np.eye(2)])
    fd = fd[[0, 2]]  # selection x@1; z@1
    assert np.abs(result.Jdh - fd).max() <= 1e-6 * np.abs(fd).max()
    assert result.cond_Jdh == pytest.approx(np.linalg.cond(fd), rel=1e-6)
