"""Revolute loops: a loop closed by a pin (a point and one axis, 5 rows), in the ``pm:`` format
(``type="revolute" axis=``), the task key ``loops: {name: revolute}`` and ``from_pinocchio``
(a frame loop with a mask). Checked independently: the constraint's Jacobian against central
differences of its own residual, the engine's J against central differences of the forward
closure, and the loop's rows against Pinocchio's point anchor (its first three rows)."""

import numpy as np
import pinocchio as pin
import pytest

import pm_dhj
from pm_dhj.core.errors import InputError, ModelError
from pm_dhj.kinematics.revolute_loop import RevoluteAnchorConstraintModel

LINK = (
    '<link name="{n}"><inertial><mass value="1"/><inertia ixx="1e-3" ixy="0" ixz="0" '
    'iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>'
)
JOINT = (
    '<joint name="{n}" type="revolute"><origin xyz="{xyz}" rpy="0 0 0"/><parent link="{p}"/>'
    '<child link="{c}"/><axis xyz="{axis}"/>'
    '<limit lower="-6.3" upper="6.3" effort="1" velocity="1"/></joint>'
)


def four_bar(kind="revolute", axis=None, spin=False):
    """A four-bar of our own (crank 0.1 m, coupler 0.25 m, rocker 0.2 m, ground 0.3 m, every
    axis z) closed between coupler and rocker by a loop of ``kind``. ``spin``: the rocker may
    also turn about its own length (an x joint), which only a pin's axis rows hold."""
    links = ["base", "crank", "coupler", "rocker"] + (["rocker_base"] if spin else [])
    joints = JOINT.format(n="j_crank", xyz="0 0 0", p="base", c="crank", axis="0 0 1")
    joints += JOINT.format(n="j_coupler", xyz="0.1 0 0", p="crank", c="coupler", axis="0 0 1")
    if spin:
        joints += JOINT.format(n="j_rocker", xyz="0.3 0 0", p="base", c="rocker_base", axis="0 0 1")
        joints += JOINT.format(n="j_spin", xyz="0 0 0", p="rocker_base", c="rocker", axis="1 0 0")
    else:
        joints += JOINT.format(n="j_rocker", xyz="0.3 0 0", p="base", c="rocker", axis="0 0 1")
    ax = f' axis="{axis}"' if axis else ""
    pm = (
        '<pm:parallel_manipulator platform="coupler" motion="joints" selection="y@1">'
        '<pm:actuated joint="j_crank"/>'
        f'<pm:loop name="pin" type="{kind}"{ax}><pm:frame link="coupler" xyz="0.25 0 0"/>'
        '<pm:frame link="rocker" xyz="0.2 0 0"/></pm:loop>'
        '<pm:point name="P" link="coupler" xyz="0.12 0.03 0"/>'
        '<pm:home><pm:joint name="j_crank" value="1.0"/><pm:joint name="j_coupler" value="-0.9"/>'
        '<pm:joint name="j_rocker" value="1.6"/></pm:home></pm:parallel_manipulator>'
    )
    return (
        '<?xml version="1.0"?><robot name="four_bar" '
        'xmlns:pm="https://github.com/pm-dhj/closed-loop-urdf">'
        + "".join(LINK.format(n=n) for n in links)
        + joints
        + pm
        + "</robot>"
    )


def _load(tmp_path, name="four_bar", task=None, **kw):
    path = tmp_path / f"{name}.urdf"
    path.write_text(four_bar(**kw))
    if task is not None:
        (tmp_path / f"{name}.pm.yaml").write_text(task)
    return pm_dhj.load(path)


def _point(engine, q):
    data = engine.model.createData()
    pin.framesForwardKinematics(engine.model, data, q)
    return data.oMf[engine.point_frames[0]].act(engine.point_offsets[0])


def test_the_constraint_jacobian_is_the_derivative_of_its_residual(tmp_path):
    engine = _load(tmp_path, spin=True)
    cm = engine.constraint_models[0]
    assert isinstance(cm, RevoluteAnchorConstraintModel) and cm.residualSize() == 5
    model, rng = engine.model, np.random.default_rng(3)

    def residual(q):
        data, cd = model.createData(), cm.createData()
        pin.computeJointJacobians(model, data, q)
        cm.calc(model, data, cd)
        return cd.constraint_position_error.copy(), cm.jacobian(model, data, cd)

    for _ in range(3):
        q = pin.integrate(model, engine.q_home, rng.normal(0, 0.4, model.nv))
        jac = residual(q)[1]
        h = 1e-6
        fd = np.column_stack(
            [
                (
                    residual(pin.integrate(model, q, h * e))[0]
                    - residual(pin.integrate(model, q, -h * e))[0]
                )
                / (2 * h)
                for e in np.eye(model.nv)
            ]
        )
        assert np.abs(jac - fd).max() <= 1e-7 * np.abs(fd).max()


def test_its_point_rows_are_pinocchios_point_anchor(tmp_path):
    """At any configuration the first three rows vanish where Pinocchio's point anchor between
    the same frames does: same distance of the anchors."""
    engine = _load(tmp_path, spin=True)
    cm = engine.constraint_models[0]
    point = pin.PointAnchorConstraintModel(
        engine.model, cm.joint1_id, cm.joint1_placement, cm.joint2_id, cm.joint2_placement
    )
    q = pin.integrate(engine.model, engine.q_home, np.full(engine.model.nv, 0.3))
    data = engine.model.createData()
    pin.computeJointJacobians(engine.model, data, q)
    mine, theirs = cm.createData(), point.createData()
    cm.calc(engine.model, data, mine)
    point.calc(engine.model, data, theirs)
    assert np.linalg.norm(mine.constraint_position_error[:3]) == pytest.approx(
        np.linalg.norm(theirs.constraint_position_error), rel=1e-12
    )


def test_a_pin_declared_as_a_weld_is_inconsistent_and_as_revolute_closes(tmp_path):
    with pytest.raises(ModelError, match="inconsistent"):
        _load(tmp_path, "weld", kind="rigid")
    engine = _load(tmp_path, "pin")
    assert engine.loops[0].kind == "revolute" and engine.mobility == 1


def test_the_axis_rows_hold_what_a_point_loop_leaves_free(tmp_path):
    """With the rocker free to spin about its length, a point loop leaves that spin idle
    (mobility 2); the pin's axis rows remove it (mobility 1). The coupler moves alike."""
    point = _load(tmp_path, "point", kind="spherical", spin=True)
    pin_loop = _load(tmp_path, "pin", spin=True)
    assert point.mobility == 2 and pin_loop.mobility == 1
    a = pm_dhj.query(pin_loop, actuated=[1.2])
    b = pm_dhj.query(point, actuated=[1.2])
    assert a.cond_Jdh == pytest.approx(b.cond_Jdh, rel=1e-9)
    assert np.allclose(a.Jdh, b.Jdh, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("unit", ["m", "mm"])
def test_the_jacobian_matches_finite_differences_of_the_closure(tmp_path, unit):
    path = tmp_path / "pin.urdf"
    path.write_text(four_bar(spin=True))
    engine = pm_dhj.load(path, unit)
    q0 = 1.2
    result = pm_dhj.query(engine, actuated=[q0])
    h = 1e-6
    fd = (
        _point(engine, engine.configuration_at_actuators([q0 + h]))
        - _point(engine, engine.configuration_at_actuators([q0 - h]))
    ) / (2 * h)
    assert result.Jdh[0, 0] == pytest.approx(fd[1], rel=1e-6)


def test_the_task_key_sets_a_loops_type(tmp_path):
    """``loops: {pin: revolute}`` retypes the file's spherical loop; the axis can be given
    (and a wrong one does not close)."""
    engine = _load(tmp_path, "keyed", task="loops: {pin: revolute}\n", kind="spherical", spin=True)
    assert engine.loops[0].kind == "revolute" and engine.mobility == 1
    flipped = _load(
        tmp_path,
        "flipped",
        task="loops: {pin: {type: revolute, axis: [0, 0, -1]}}\n",
        kind="spherical",
        spin=True,
    )
    assert flipped.loops[0].kind == "revolute" and flipped.mobility == 1
    with pytest.raises(ModelError, match="inconsistent"):  # a pin about x cannot close here
        _load(
            tmp_path,
            "across",
            task="loops: {pin: {type: revolute, axis: [1, 0, 0]}}\n",
            kind="spherical",
            spin=True,
        )
    for bad, words in (
        ("loops: {nope: revolute}\n", "'nope' is no loop"),
        ("loops: {pin: hinge}\n", "spherical, revolute, rigid"),
        ("loops: {pin: {type: spherical, axis: [1, 0, 0]}}\n", "axis is for a revolute"),
    ):
        with pytest.raises(ModelError, match=words):
            _load(tmp_path, "bad", task=bad, kind="spherical", spin=True)


def test_from_pinocchio_takes_a_frame_loop_with_a_mask(tmp_path):
    """A weld of Pinocchio's with the mask [1, 1, 1, 1, 1, 0] is the pin about its z."""
    reference = _load(tmp_path, "pin", spin=True)
    path = tmp_path / "weld.urdf"
    path.write_text(four_bar(kind="spherical", spin=True))
    model = pin.buildModelFromUrdf(str(path))
    cm = reference.constraint_models[0]
    weld = pin.FrameAnchorConstraintModel(
        model, cm.joint1_id, cm.joint1_placement, cm.joint2_id, cm.joint2_placement
    )
    weld.name = "pin"
    q = {"j_crank": 1.0, "j_coupler": -0.9, "j_rocker": 1.6}
    common = dict(actuated=["j_crank"], platform="coupler", points={"P": [0.12, 0.03, 0.0]})
    engine = pm_dhj.from_pinocchio(
        model, [weld], **common, home_q=q, loop_masks={"pin": [1, 1, 1, 1, 1, 0]}
    )
    assert engine.loops[0].kind == "revolute" and engine.mobility == 1
    a = pm_dhj.query(engine, actuated=[1.2], selection="y@1")
    b = pm_dhj.query(reference, actuated=[1.2])
    assert a.cond_Jdh == pytest.approx(b.cond_Jdh, rel=1e-9)
    rebuilt = engine.recipe()("mm")  # a revolute loop survives the rebuild in another unit
    assert rebuilt.loops[0].kind == "revolute"
    with pytest.raises(InputError, match="loop_masks"):
        pm_dhj.from_pinocchio(model, [weld], **common, loop_masks={"pin": [1, 1, 0, 1, 1, 1]})
