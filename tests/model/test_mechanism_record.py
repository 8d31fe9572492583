"""The mechanism is a frozen record (issue 31): nothing writes onto it after it is built, the
generic engine wraps it and reads its fields through, and ``from_pinocchio`` takes a ``Task``
as the one description of the task (the keywords build one)."""

import dataclasses
import functools

import numpy as np
import pinocchio as pin
import pytest

import pm_dhj
from pm_dhj.core.errors import InputError
from pm_dhj.engines.protocol import Actuators, Poses
from pm_dhj.mechanism import Mechanism, PointSpec, Task
from pm_dhj.model import BUNDLED_MODEL, load
from pm_dhj.model.registry import MODELS_DIR

POSE = np.array([0.0, 0.0, 0.0, 0.1, 0.05, 0.0])
MJCF = MODELS_DIR.parent / "mjcf" / "pm_2pus_2prs.xml"
KEYWORDS = dict(
    actuated=["slider_1", "slider_2", "slider_3", "slider_4"],
    platform="platform",
    motion="TyTzRxRy",
    selection="y@(1,3); z@1; z@2; z@3",
)


@pytest.fixture(scope="module")
def engine():
    return load(BUNDLED_MODEL)


def test_the_engine_wraps_a_frozen_record_and_reads_its_fields(engine):
    mech = engine.mechanism
    assert isinstance(mech, Mechanism)
    assert engine.model is mech.model and engine.q_home is mech.q_home
    assert engine.actuated == mech.actuated and engine.size == mech.size
    for name in ("q_home", "model", "limbs", "anything"):
        with pytest.raises(AttributeError):
            setattr(mech, name, None)
    with pytest.raises(AttributeError):
        del mech.q_home
    with pytest.raises(ValueError):
        mech.q_home[0] = 1.0  # arrays are read-only views
    with pytest.raises(ValueError):
        mech.constraint_weights[0] = 1.0


def test_queries_and_sweeps_write_nothing_onto_the_record(engine):
    """Only the record's own cached_property values may appear in its ``__dict__``; what the
    kinematics derive (screw reference, compiled tree, working mode) is kept beside it."""
    mech = engine.mechanism
    fields = {f.name for f in dataclasses.fields(Mechanism)}
    cached = {
        name
        for name in dir(Mechanism)
        if isinstance(getattr(Mechanism, name, None), functools.cached_property)
    }
    pm_dhj.query(engine, pose=POSE)
    from pm_dhj.study.grid import Grid
    from pm_dhj.study.sweep import sweep

    grid = Grid(y=[0.0], z=[0.0], rx=np.linspace(-0.1, 0.1, 3), ry=np.linspace(-0.1, 0.1, 3))
    sweep(engine, grid, units=("m",), progress=False)
    from pm_dhj.kinematics.cache import _DERIVED

    assert {"screw_reference", "compiled_kinematics"} <= set(_DERIVED[mech])  # kept beside
    extra = set(vars(mech)) - fields
    assert extra <= cached, sorted(extra - cached)
    assert set(vars(engine)) == {"mechanism", "capabilities"}


def test_the_bundled_query_keeps_its_number(engine):
    """The reference value of the bundled 2PUS-2PRS at this pose (same before the record)."""
    assert pm_dhj.query(engine, pose=POSE).cond_Jdh == pytest.approx(141.64706873053544, rel=1e-12)


def test_capabilities_are_declared(engine):
    caps = engine.capabilities
    assert caps.inputs == frozenset({"poses", "actuators"}) and not caps.joint_space
    assert caps.configurations and caps.assembly_mode and caps.differentiable
    assert caps.jacobian_source == engine.mechanism.jacobian_source == "screws"


def test_the_door_takes_poses_and_actuator_values(engine):
    """``evaluate(Poses)`` is the pose evaluation; ``evaluate(Actuators)`` closes each row by
    forward continuation and evaluates the poses reached: its configurations hold the given
    actuator values, and its poses are the forward kinematics of those configurations."""
    poses = np.array([POSE, POSE + [0, 0, 0, 0.02, 0, 0]])
    bare, wrapped = engine.evaluate(poses), engine.evaluate(Poses(poses))
    assert np.array_equal(bare.inverse_jacobian_t, wrapped.inverse_jacobian_t)
    actuators = np.array([c[engine.actuated_idx_q] for c in bare.configurations])
    state = engine.evaluate(Actuators(actuators))
    assert state.reachable.all()
    for k in range(len(actuators)):
        q = state.configurations[k]
        assert np.allclose(q[engine.actuated_idx_q], actuators[k], rtol=1e-9, atol=0)
        data = engine.model.createData()
        pin.framesForwardKinematics(engine.model, data, q)
        frame = data.oMf[engine.platform_frame]
        assert np.allclose(state.pose[k, :3], frame.translation, rtol=0, atol=1e-9 * engine.size)
    # an actuator row that does not close is marked, not raised
    far = engine.evaluate(Actuators(actuators[:1] + [10 * engine.size, 0, 0, 0]))
    assert not far.reachable[0] and far.problems[0]


def test_the_door_of_a_joint_space_task_is_the_joint_space_state(tmp_path):
    from tests.helpers import DATA

    text = (DATA / "planar" / "pm_3rpr.urdf").read_text()
    path = tmp_path / "rpr_joints.urdf"
    path.write_text(text.replace('motion="TxTyRz"', 'motion="joints"'))
    arm = load(path)
    assert arm.capabilities.joint_space and arm.capabilities.inputs == frozenset({"actuators"})
    q = np.array([[0.36, 0.37, 0.37]])
    a, b = arm.evaluate(q), arm.joint_arm().evaluate(q)
    assert np.array_equal(a.forward_jacobian, b.forward_jacobian)


def _pinocchio_objects():
    model, points, frames = pin.buildModelAndConstraintsFromMJCF(str(MJCF))[:3]
    return model, list(points) + list(frames)


def test_from_pinocchio_takes_a_task():
    by_file = load(MJCF)
    points = {n: tuple(p) for n, p in zip(by_file.point_names, by_file.point_offsets)}
    model, cms = _pinocchio_objects()
    by_keywords = pm_dhj.from_pinocchio(
        model, cms, points=points, home=by_file.home_pose, **KEYWORDS
    )
    task = Task(
        actuated=tuple(KEYWORDS["actuated"]),
        platform="platform",
        points=tuple(PointSpec(n, "platform", xyz) for n, xyz in points.items()),
        motion=KEYWORDS["motion"],
        selection=KEYWORDS["selection"],
        home_pose=tuple(by_file.home_pose),
    )
    by_task = pm_dhj.from_pinocchio(model, cms, task)
    a, b = pm_dhj.query(by_keywords, pose=POSE), pm_dhj.query(by_task, pose=POSE)
    assert b.cond_Jdh == pytest.approx(a.cond_Jdh, rel=1e-12)
    assert by_task.mechanism.task == task


def test_from_pinocchio_refuses_a_task_and_keywords_together():
    model, cms = _pinocchio_objects()
    with pytest.raises(InputError, match="motion=") as info:
        pm_dhj.from_pinocchio(model, cms, Task(actuated=("slider_1",)), motion="TyTzRxRy")
    assert info.value.param == "motion"
    with pytest.raises(InputError, match="task") as info:
        pm_dhj.from_pinocchio(model, cms, {"actuated": ["slider_1"]})
    assert info.value.param == "task"
    with pytest.raises(TypeError, match="'actuated'"):
        pm_dhj.from_pinocchio(model, cms, platform="platform", points={})


def test_what_is_derived_beside_the_record_dies_with_it():
    """The kinematics' cache is keyed weakly by the record: dropping the engine frees both."""
    import gc
    import weakref

    from pm_dhj.kinematics.cache import _DERIVED

    engine = load(BUNDLED_MODEL)
    pm_dhj.query(engine, pose=POSE)
    record = weakref.ref(engine.mechanism)
    assert record() in _DERIVED
    del engine
    gc.collect()
    assert record() is None
