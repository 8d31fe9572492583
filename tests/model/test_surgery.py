"""Model surgery (``pm_dhj.build.surgery``): locking joints with Pinocchio's own reduction of
the model and of its visual geometry. A visual keeps its world placement: in the reduced model
at the reduced configuration it is where it was in the full model at the full one."""

import numpy as np
import pinocchio as pin
import pytest

from pm_dhj.build import surgery

BOX = '<geometry><box size="0.1 0.02 0.02"/></geometry>'
LIMIT = '<limit lower="-3" upper="3" effort="1" velocity="1"/>'
URDF = f"""<robot name="chain">
  <link name="base"><visual><origin xyz="0 0 0.01"/>{BOX}</visual></link>
  <link name="l1"><visual><origin xyz="0.1 0 0" rpy="0 0.3 0"/>{BOX}</visual></link>
  <link name="l2"><visual><origin xyz="0.05 0.01 0" rpy="0.2 0 0.1"/>{BOX}</visual></link>
  <link name="l3"><visual><origin xyz="0 0 0.03"/>{BOX}</visual></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>{LIMIT}</joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.2 0 0"/><axis xyz="0 1 0"/>{LIMIT}</joint>
  <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.1 0 0"/><axis xyz="1 0 0"/>{LIMIT}</joint>
</robot>"""


def _world(model, geometry, q):
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    out = {}
    for obj in geometry.geometryObjects:
        out[obj.name] = (data.oMi[obj.parentJoint] * obj.placement).homogeneous
    return out


@pytest.mark.parametrize("locked", [["j1"], ["j2"], ["j1", "j3"]])
def test_locked_joints_keep_every_visual_where_it_was(locked):
    model = pin.buildModelFromXML(URDF)
    visual = pin.buildGeomFromUrdfString(model, URDF, pin.GeometryType.VISUAL)
    q_full = np.array([0.7, -0.4, 0.05])
    ids = [model.getJointId(n) for n in locked]
    reduced, geometry = surgery.reduced_model(model, visual, ids, q_full)
    assert reduced.njoints == model.njoints - len(ids)
    q_red = surgery.reduced_configuration(model, reduced, q_full)
    before, after = _world(model, visual, q_full), _world(reduced, geometry, q_red)
    assert before.keys() == after.keys() and len(before) == 4
    for name in before:
        assert np.allclose(after[name], before[name], rtol=0, atol=1e-12), name
    # and they move with the joints left
    q_moved = q_red + 0.1
    moved = _world(reduced, geometry, q_moved)
    assert any(not np.allclose(moved[n], after[n]) for n in after)


def test_no_visual_model_reduces_the_kinematic_model_alone():
    model = pin.buildModelFromXML(URDF)
    reduced, geometry = surgery.reduced_model(model, None, [1], np.zeros(3))
    assert geometry is None and reduced.nq == 2
