"""Conformance: real closed-loop files nobody here wrote, loaded as their authors wrote them.

* Gepetto's example-parallel-robots (BSD-3): the five-bar and the delta from
  ``../shared/fixtures/gepetto`` (read there, never committed; skipped where absent); the
  whole set where ``$PM_DHJ_EXAMPLE_PARALLEL_ROBOTS``
  names a checkout's ``robots`` folder (fetched, never committed). A robot with a
  platform-like end body has a task in ``tests/data/conformance`` and gets a checked ``J``:
  central finite differences of the forward closure, in m and in mm. The others load and
  report their mobility, or fail in one line naming the file and the loop.
* example-robot-data's Cassie SDF (installed with the package), with the example task.
"""

import os
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import pm_dhj
from pm_dhj.formats.robots import closed_loop_path
from tests.helpers import GEPETTO, needs_gepetto

DATA = Path(__file__).parents[1] / "data"
TASKS = DATA / "conformance"
CASSIE_TASK = Path(__file__).parents[2] / "examples" / "tasks" / "cassie_left_foot.pm.yaml"
EXTERNAL = os.environ.get("PM_DHJ_EXAMPLE_PARALLEL_ROBOTS")
STEP = 1e-5
"""Finite-difference step: rad, or model sizes for prismatic actuators."""


def platform_twist_fd(engine, q_a, step=STEP):
    """Central differences of the forward closure: the platform frame's twist ``[v; w]``
    (world axes) per actuator rate (6, n), from placements only (no Jacobian)."""
    unit = np.where(engine.actuated_lengths, engine.size, 1.0)
    columns = []
    for k in range(engine.n_actuated):
        dq = np.zeros(engine.n_actuated)
        dq[k] = step * unit[k]
        ends = []
        for sign in (1.0, -1.0):
            q = engine.configuration_at_actuators(q_a + sign * dq)
            data = engine.model.createData()
            pin.framesForwardKinematics(engine.model, data, q)
            ends.append(data.oMf[engine.platform_frame].copy())
        plus, minus = ends
        v = (plus.translation - minus.translation) / (2 * dq[k])
        w = pin.log3(plus.rotation @ minus.rotation.T) / (2 * dq[k])
        columns.append(np.r_[v, w])
    return np.array(columns).T


def forward_jacobian(engine, q_a):
    """``J`` (6, n) of the library at actuator values ``q_a`` and the record's cond(J_dh)."""
    result = pm_dhj.query(engine, actuated=q_a)
    return result.Ja, result.cond_Jdh


def working_point(engine):
    """The home's actuators nudged off the home (a home may sit at a singularity)."""
    q = engine.q_home[engine.actuated_idx_q].copy()
    unit = np.where(engine.actuated_lengths, engine.size, 1.0)
    return q + 0.02 * unit * np.linspace(1.0, -1.0, engine.n_actuated)


def check_engine(path, task):
    """J against finite differences (rel 1e-6 of its scale) in m; the same J_dh index and J
    (scaled) in mm."""
    metre = pm_dhj.load(path, task=task)
    q_a = working_point(metre)
    jac, cond = forward_jacobian(metre, q_a)
    fd = platform_twist_fd(metre, q_a)
    scale = np.abs(jac).max()
    assert np.abs(jac - fd).max() <= 1e-6 * scale, (path, np.abs(jac - fd).max() / scale)
    milli = pm_dhj.load(path, length_unit="mm", task=task)
    q_mm = np.where(metre.actuated_lengths, q_a * 1000, q_a)
    jac_mm, cond_mm = forward_jacobian(milli, q_mm)
    rows = np.r_[np.full(3, 1000.0), np.ones(3)]
    cols = np.where(metre.actuated_lengths, 1e-3, 1.0)
    assert np.allclose(jac_mm, rows[:, None] * jac * cols, rtol=1e-6, atol=1e-6 * scale * 1e3)
    assert cond_mm == pytest.approx(cond, rel=1e-6)
    return np.abs(jac - fd).max() / scale


@needs_gepetto
def test_gepetto_five_bar_and_delta():
    for name in ("5bar_linkage", "robot_delta"):
        path = GEPETTO / name / "robot.urdf"
        task = TASKS / f"{name}.pm.yaml"
        assert check_engine(path, task if task.exists() else None) < 1e-6


def test_cassie_sdf_foot_by_joint_values():
    path = closed_loop_path("erd:cassie")
    assert path.name == "cassie_v2.sdf"
    engine = pm_dhj.load("erd:cassie", task=CASSIE_TASK)
    assert engine.joint_space and engine.n_actuated == 5
    assert check_engine(path, CASSIE_TASK) < 1e-6


def test_cassie_lists_its_four_loops_without_a_task():
    engine = pm_dhj.load("erd:cassie")
    assert [lp.kind for lp in engine.loops] == ["spherical"] * 4
    assert engine.platform is None and engine.mobility == 18


def _external_robots():
    if not EXTERNAL:
        return []
    return sorted(p.parent.name for p in Path(EXTERNAL).glob("*/robot.urdf"))


@pytest.mark.skipif(not EXTERNAL, reason="PM_DHJ_EXAMPLE_PARALLEL_ROBOTS not set")
@pytest.mark.parametrize("name", _external_robots())
def test_every_gepetto_robot(name):
    path = Path(EXTERNAL) / name / "robot.urdf"
    task = TASKS / f"{name}.pm.yaml"
    if task.exists():
        assert check_engine(path, task) < 1e-6
        return
    try:
        engine = pm_dhj.load(path)
    except pm_dhj.ModelError as exc:
        message = str(exc)
        assert message.startswith(str(path)) and "\n" not in message
        return
    assert engine.mobility > 0 and engine.loops
