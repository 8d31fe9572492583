"""URDF's rotation convention at the boundary: visuals drawn where the joints are, loop ``rpy``
read as URDF reads it (fixed-axis roll-pitch-yaw, R = Rz(yaw) Ry(pitch) Rx(roll))."""

import numpy as np
import pinocchio as pin
import pytest

from pm_dhj.model import MECHANISMS, load
from pm_dhj.model.generator import _rpy_z_onto

TOL = 1e-9


def _rod_visuals(clm, data, gdata):
    """World end points (2, 3) and axis of every cylinder on a limb link."""
    platform_joint = clm.model.frames[clm.platform_frame].parentJoint
    for k, geom in enumerate(clm.visual_model.geometryObjects):
        if geom.parentJoint in (0, platform_joint) or type(geom.geometry).__name__ != "Cylinder":
            continue
        placement = gdata.oMg[k]
        axis = placement.rotation[:, 2]
        half = geom.geometry.halfLength * axis
        yield (
            geom.name,
            np.array([placement.translation - half, placement.translation + half]),
            axis,
        )


def _joint_centres(clm, data):
    """Origins of every joint and both closure points of every loop, world frame (N, 3)."""
    centres = [data.oMi[j].translation for j in range(1, clm.model.njoints)]
    for cm in clm.constraint_models:
        centres.append(data.oMi[cm.joint1_id].act(cm.joint1_placement.translation))
        centres.append(data.oMi[cm.joint2_id].act(cm.joint2_placement.translation))
    return np.array(centres)


def _configurations(name):
    """The closed home configuration and a spread of closed configurations of the URDF."""
    clm = load(MECHANISMS[name].urdf)
    rng = np.random.default_rng(7)
    poses = np.tile(clm.home_pose, (8, 1))
    poses[1:, list(clm.motion.independent)] += rng.uniform(-1, 1, (7, clm.motion.dof)) * np.array(
        [0.03 if i < 3 else 0.25 for i in clm.motion.independent]
    )
    state = clm.evaluate(poses)
    assert state.reachable.sum() >= 6, state.problems
    return clm, state.configurations[state.reachable]


@pytest.mark.parametrize("name", list(MECHANISMS))
def test_every_rod_visual_runs_between_the_joint_centres_it_joins(name):
    clm, configurations = _configurations(name)
    data, gdata = clm.model.createData(), pin.GeometryData(clm.visual_model)
    checked = 0
    for q in configurations:
        pin.forwardKinematics(clm.model, data, q)
        pin.updateGeometryPlacements(clm.model, data, clm.visual_model, gdata)
        centres = _joint_centres(clm, data)
        for label, ends, axis in _rod_visuals(clm, data, gdata):
            gaps = np.linalg.norm(ends[:, None, :] - centres[None], axis=-1)  # (2, n_centres)
            end, start = np.unravel_index(np.argmin(gaps), gaps.shape)
            assert gaps[end, start] <= TOL, (
                f"{name} {label}: no end on a joint centre ({gaps.min():.3g} m)"
            )
            # the visual points at another joint centre: it lies on the visual's axis line
            offsets = centres - centres[start]
            far = np.linalg.norm(offsets, axis=-1) > 1e-3
            off_line = np.linalg.norm(np.cross(offsets[far], axis), axis=-1)
            assert off_line.min() <= TOL, (
                f"{name} {label}: points {off_line.min():.3g} m off its joint"
            )
            checked += 1
    assert checked >= 3 * len(configurations)


def test_rpy_written_by_the_generator_is_urdf_rpy():
    for vector in ([0.3, -0.2, 0.9], [-0.5, 0.4, 0.1], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]):
        rpy = _rpy_z_onto(np.array(vector))
        # URDF's reading, written out by hand: R = Rz(yaw) Ry(pitch) Rx(roll)
        (cr, sr), (cp, sp), (cy, sy) = ((np.cos(a), np.sin(a)) for a in rpy)
        rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
        ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
        rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
        unit = np.array(vector) / np.linalg.norm(vector)
        assert np.allclose((rz @ ry @ rx)[:, 2], unit, atol=1e-12), vector


RIGID_LOOP = """<?xml version="1.0"?>
<robot name="weld" xmlns:pm="https://github.com/pm-dhj/closed-loop-urdf">
  <link name="base"/>
  <link name="block"/>
  <link name="crank"/>
  <joint name="float" type="floating"><parent link="base"/><child link="block"/></joint>
  <joint name="turn" type="revolute">
    <origin xyz="0.1 0 0" rpy="0 0 0"/><parent link="base"/><child link="crank"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <pm:parallel_manipulator>
    <pm:actuated joint="turn"/>
    <pm:loop name="weld" type="rigid">
      <pm:frame link="crank" xyz="0.2 0.05 -0.1" rpy="0.4 -0.7 1.1"/>
      <pm:frame link="block" xyz="0.03 0 0.02" rpy="-0.3 0.5 0.2"/>
    </pm:loop>
  </pm:parallel_manipulator>
</robot>
"""


def test_rigid_loop_with_rpy_closes_to_the_frame_urdf_gives(tmp_path):
    path = tmp_path / "weld.urdf"
    path.write_text(RIGID_LOOP)
    clm = load(path)
    data = clm.model.createData()
    pin.framesForwardKinematics(clm.model, data, clm.q_home)

    def side(link, xyz, rpy):
        frame = data.oMf[clm.model.getFrameId(link)]
        return frame * pin.SE3(pin.rpy.rpyToMatrix(np.array(rpy)), np.array(xyz))

    a = side("crank", [0.2, 0.05, -0.1], [0.4, -0.7, 1.1])
    b = side("block", [0.03, 0.0, 0.02], [-0.3, 0.5, 0.2])
    assert np.allclose(a.homogeneous, b.homogeneous, atol=1e-9)
    # and not the frame that the project's Euler order (Rx Ry Rz) would give
    wrong = data.oMf[clm.model.getFrameId("crank")] * pin.SE3(
        pin.utils.rotate("x", 0.4) @ pin.utils.rotate("y", -0.7) @ pin.utils.rotate("z", 1.1),
        np.array([0.2, 0.05, -0.1]),
    )
    assert not np.allclose(wrong.rotation, b.rotation, atol=1e-3)
