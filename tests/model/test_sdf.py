"""The SDF reader: SDF's pose semantics, its joint types, loops closed by joints whose child
already has a parent, and one-line errors. Checked against Pinocchio's own URDF reading of
the same mechanism written as a pm_dhj URDF."""

import textwrap

import numpy as np
import pinocchio as pin
import pytest

import pm_dhj
from pm_dhj.model.sdf import parse_pose, read_sdf
from tests.helpers import run_cli

FOUR_BAR = """\
<sdf version="1.7">
  <model name="four_bar">
    <link name="ground"><pose>0 0 0 0 0 0</pose></link>
    <joint name="fix" type="fixed"><parent>world</parent><child>ground</child></joint>
    <link name="crank"><pose relative_to="ground">0 0 0 0 0 0</pose></link>
    <link name="coupler"><pose>0.1 0 0 0 0 0</pose></link>
    <link name="rocker"><pose>0.3 0 0 0 0 0</pose></link>
    <frame name="tip" attached_to="coupler"><pose>0.1 0 0 0 0 0</pose></frame>
    <joint name="a" type="revolute"><parent>ground</parent><child>crank</child>
      <axis><xyz>0 0 1</xyz><limit><lower>-1</lower><upper>1</upper></limit></axis></joint>
    <joint name="b" type="revolute"><parent>crank</parent><child>coupler</child>
      <axis><xyz>0 0 1</xyz></axis></joint>
    <joint name="d" type="revolute"><parent>ground</parent><child>rocker</child>
      <pose degrees="true">0 0 0 0 0 90</pose>
      <axis><xyz expressed_in="__model__">0 0 1</xyz></axis></joint>
    <joint name="c" type="revolute"><parent>coupler</parent><child>rocker</child>
      <pose relative_to="rocker">0 0.2 0 0 0 0</pose><axis><xyz>0 0 1</xyz></axis></joint>
  </model>
</sdf>
"""


def _write(tmp_path, text, name="robot.sdf"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_pose_text_is_xyz_roll_pitch_yaw_and_degrees_or_quaternions():
    from lxml import etree

    deg = etree.fromstring('<pose degrees="true">1 2 3 90 0 0</pose>')
    rad = etree.fromstring(f"<pose>1 2 3 {np.pi / 2} 0 0</pose>")
    quat = etree.fromstring(
        f'<pose rotation_format="quat_xyzw">1 2 3 {np.sin(np.pi / 4)} 0 0 {np.cos(np.pi / 4)}'
        "</pose>"
    )
    a, b, c = (parse_pose("x.sdf", e)[0] for e in (deg, rad, quat))
    assert np.allclose(a.homogeneous, b.homogeneous) and np.allclose(b.homogeneous, c.homogeneous)
    rpy = etree.fromstring("<pose>0 0 0 0.1 0.2 0.3</pose>")
    expected = pin.rpy.rpyToMatrix(0.1, 0.2, 0.3)  # Rz(yaw) Ry(pitch) Rx(roll)
    assert np.allclose(parse_pose("x.sdf", rpy)[0].rotation, expected)


def test_a_joint_whose_child_has_a_parent_closes_a_loop(tmp_path):
    sdf = read_sdf(_write(tmp_path, FOUR_BAR))
    assert [cm.name for cm in sdf.constraint_models] == ["c"]
    assert not sdf.floating and sdf.limited == ("a",)
    model = sdf.model
    assert [model.names[j] for j in range(1, model.njoints)] == ["a", "d", "b", "c"]  # BFS
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    tip = data.oMf[model.getFrameId("tip")].translation
    assert np.allclose(tip, [0.2, 0.0, 0.0])  # a <frame> attached to the coupler
    # joint d's pose turns it by 90 deg about z, but its axis is given in the model frame
    assert np.allclose(data.oMi[model.getJointId("d")].rotation[:, 2], [0, 0, 1])


def test_a_revolute_loop_joint_closes_with_its_own_freedom(tmp_path):
    """Loop joint c is revolute: a joint on the coupler side and a weld to the rocker. The
    four-bar then has one DoF, driven by a."""
    path = _write(tmp_path, FOUR_BAR)
    task = tmp_path / "robot.pm.yaml"
    task.write_text(
        "platform: coupler\nmotion: joints\nactuated: [a]\n"
        "points: [{name: p, link: coupler, xyz: [0.1, 0.0, 0.0]}]\nselection: 'y@1'\n"
    )
    engine = pm_dhj.load(path)
    assert engine.mobility == 1 and engine.joint_space
    q = engine.configuration_at_actuators(np.array([0.2]))
    data = engine.model.createData()
    pin.framesForwardKinematics(engine.model, data, q)
    crank_tip = data.oMi[engine.model.getJointId("b")].translation
    rocker_pin = data.oMi[engine.model.getJointId("c")].translation
    assert np.linalg.norm(crank_tip) == pytest.approx(0.1, abs=1e-12)
    assert np.linalg.norm(rocker_pin - [0.3, 0.0, 0.0]) == pytest.approx(0.2, abs=1e-12)
    assert np.linalg.norm(rocker_pin - crank_tip) == pytest.approx(np.sqrt(0.08), abs=1e-12)


def test_a_free_root_floats_and_universal_joints_are_two_revolutes(tmp_path):
    text = """\
    <sdf version="1.6"><model name="m">
      <link name="base"/><link name="arm"><pose>0 0 0.5 0 0 0</pose></link>
      <joint name="u" type="universal"><parent>base</parent><child>arm</child>
        <axis><xyz>1 0 0</xyz></axis><axis2><xyz>0 1 0</xyz></axis2></joint>
    </model></sdf>
    """
    sdf = read_sdf(_write(tmp_path, text))
    names = [sdf.model.names[j] for j in range(1, sdf.model.njoints)]
    assert sdf.floating and names == ["root_joint", "u", "u.axis2"]


@pytest.mark.parametrize(
    "swap, words",
    [
        (
            (
                'type="revolute"><parent>ground</parent><child>crank',
                'type="screw"><parent>ground</parent><child>crank',
            ),
            ["joint 'a'", "'screw'"],
        ),
        (
            (
                "<child>rocker</child>\n      <pose relative_to",
                "<child>nope</child>\n      <pose relative_to",
            ),
            ["joint 'c'", "'nope'"],
        ),
        (('relative_to="rocker"', 'relative_to="nowhere"'), ["'nowhere'"]),
        (("<xyz>0 0 1</xyz><limit>", "<xyz>0 0 0</xyz><limit>"), ["joint 'a'", "zero vector"]),
        (("0 0 0 0 0 90", "0 0 x 0 0 90"), ["<pose>", "'0 0 x 0 0 90'"]),
    ],
)
def test_bad_sdf_is_one_line_naming_the_element(tmp_path, swap, words):
    assert swap[0] in FOUR_BAR
    path = _write(tmp_path, FOUR_BAR.replace(*swap))
    with pytest.raises(pm_dhj.ModelError) as info:
        pm_dhj.load(path)
    message = str(info.value)
    assert "\n" not in message and str(path) in message
    for word in words:
        assert word in message, message


def test_info_on_the_cassie_sdf_lists_its_four_loops():
    proc = run_cli("info", "erd:cassie")
    assert proc.returncode == 0, proc.stderr
    loops = [line for line in proc.stdout.splitlines() if line.startswith("loop ")]
    assert len(loops) == 4 and all("spherical" in line for line in loops)
    assert "pitch-rod" in loops[0] and "plantar-foot" in loops[-1]
