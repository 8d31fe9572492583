"""The SDF reader: SDF's pose semantics, its joint types, loops closed by joints whose child
already has a parent, and one-line errors. Checked against Pinocchio's own URDF reading of
the same mechanism written as a pm_dhj URDF."""

import textwrap
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import pm_dhj
from pm_dhj.formats.sdf import read_sdf
from pm_dhj.formats.sdf_file import parse_pose
from tests.helpers import rodrigues, run_cli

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


LOOP_C = '<pose relative_to="rocker">0 0.2 0 0 0 0</pose><axis><xyz>0 0 1</xyz></axis></joint>'


@pytest.mark.parametrize(
    "kind, axes",
    [
        ("revolute", "<axis><xyz>0 0 1</xyz></axis>"),
        ("revolute2", "<axis><xyz>0 0 1</xyz></axis><axis2><xyz>1 0 0</xyz></axis2>"),
    ],
)
def test_a_revolute_loop_joint_closes_with_its_own_freedom(tmp_path, kind, axes):
    """Loop joint c is revolute (or revolute2: its second axis, along the coupler, cannot
    move in the planar loop): a joint on the coupler side and a weld to the rocker. The
    four-bar then has one DoF, driven by a."""
    swap = ('<joint name="c" type="revolute">', f'<joint name="c" type="{kind}">')
    assert swap[0] in FOUR_BAR and LOOP_C in FOUR_BAR
    text = FOUR_BAR.replace(*swap).replace(
        LOOP_C, LOOP_C.replace("<axis><xyz>0 0 1</xyz></axis>", axes)
    )
    path = _write(tmp_path, text)
    task = tmp_path / "robot.pm.yaml"
    task.write_text(
        "platform: coupler\nmotion: joints\nactuated: [a]\n"
        "points: [{name: p, link: coupler, xyz: [0.1, 0.0, 0.0]}]\nselection: 'y@1'\n"
    )
    engine = pm_dhj.load(path)
    assert engine.mobility == 1 and engine.joint_space
    assert engine.model.existJointName("c.axis2") == (kind == "revolute2")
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


# --- SDF version semantics (files of our own, tests/data/sdf) ---------------------------------

SDF_DATA = Path(__file__).resolve().parents[1] / "data" / "sdf"
# world axes at q = 0, derived by hand in each file's header comment
AXES = {
    "axes_1_4.sdf": {"hinge": (0, 1, 0), "wrist": (0, 0, 1), "wrist.axis2": (-1, 0, 0)},
    "axes_1_5.sdf": {"hinge": (0, 1, 0), "wrist": (1, 0, 0), "wrist.axis2": (0, 0, 1)},
}
ORIGINS = {"hinge": (1.0, 0, 0), "wrist": (0.8, 0, 0), "wrist.axis2": (0.8, 0, 0)}


def _world_axes(model, data):
    axes = {}
    for jid in range(1, model.njoints):
        if model.joints[jid].nv == 1:
            column = pin.getJointJacobian(model, data, jid, pin.ReferenceFrame.WORLD)
            axes[model.names[jid]] = column[3:, model.joints[jid].idx_v]
    return axes


@pytest.mark.parametrize("name", sorted(AXES))
def test_joint_axes_are_in_the_frame_the_sdf_version_means(name):
    """SDF <= 1.4: <xyz> in the model frame; 1.5: the joint frame unless
    use_parent_model_frame; revolute2 is two revolutes (axis, then axis2 carried by it). The
    tip at q = (0.3, -0.4, 0.5) is the product of exponentials of the hand-derived axes."""
    sdf = read_sdf(SDF_DATA / name)
    model = sdf.model
    assert [model.names[j] for j in range(1, model.njoints)] == ["hinge", "wrist", "wrist.axis2"]
    data = model.createData()
    pin.computeJointJacobians(model, data, pin.neutral(model))
    axes = _world_axes(model, data)
    for joint, axis in AXES[name].items():
        assert np.allclose(axes[joint], axis, atol=1e-12), (joint, axes[joint])
    q = np.array([0.3, -0.4, 0.5])
    expected = np.array([0.8, -0.1, 0.0])
    for joint, angle in reversed(list(zip(["hinge", "wrist", "wrist.axis2"], q))):
        origin = np.array(ORIGINS[joint])
        expected = origin + rodrigues(angle * np.array(AXES[name][joint])) @ (expected - origin)
    pin.framesForwardKinematics(model, data, q)
    assert np.allclose(data.oMf[model.getFrameId("tip")].translation, expected, atol=1e-12)


@pytest.mark.parametrize(
    "version, axis, words",
    [
        (
            "1.7",
            "<xyz>0 0 1</xyz><use_parent_model_frame>1</use_parent_model_frame>",
            ["joint 'a'", "use_parent_model_frame", "expressed_in"],
        ),
        ("1.5", '<xyz expressed_in="__model__">0 0 1</xyz>', ["joint 'a'", "expressed_in", "1.5"]),
        ("1.4", '<xyz expressed_in="__model__">0 0 1</xyz>', ["joint 'a'", "model frame"]),
        ("", "<xyz>0 0 1</xyz>", ["version"]),
        (
            "1.4",
            "<xyz>0 0 1</xyz><use_parent_model_frame>0</use_parent_model_frame>",
            ["model frame"],
        ),
        ("2.0", "<xyz>0 0 1</xyz>", ["version", "'2.0'"]),
    ],
)
def test_an_axis_of_another_versions_form_is_refused(tmp_path, version, axis, words):
    """An element whose meaning belongs to another version is refused, never guessed."""
    text = (
        f'<sdf version="{version}"><model name="m"><link name="base"/><link name="arm"/>'
        '<joint name="fix" type="fixed"><parent>world</parent><child>base</child></joint>'
        '<joint name="a" type="revolute"><parent>base</parent><child>arm</child>'
        f"<axis>{axis}</axis></joint></model></sdf>"
    )
    path = _write(tmp_path, text)
    with pytest.raises(pm_dhj.ModelError) as info:
        read_sdf(path)
    message = str(info.value)
    assert "\n" not in message and str(path) in message
    for word in words:
        assert word in message, message
    read_sdf(
        _write(tmp_path, text.replace(axis, "<xyz>0 0 1</xyz>").replace(f'"{version}"', '"1.6"'))
    )


@pytest.mark.parametrize(
    "swap, words",
    [
        (
            ('<link name="rocker">', '<link name="rocker"/><link name="rocker">'),
            ["'rocker'", "<link>", "line"],
        ),
        (('<joint name="b"', '<joint name="a"'), ["'a'", "<joint>"]),
        (('<frame name="tip"', '<frame name="crank"'), ["'crank'", "<link>", "<frame>"]),
        (('<joint name="c"', '<joint name="coupler"'), ["'coupler'", "<link>", "<joint>"]),
        (('<link name="crank">', '<link name="world">'), ["'world'", "reserves"]),
        (
            ("</model>", '</model><model name="four_bar"><link name="x"/></model>'),
            ["'four_bar'", "<model>"],
        ),
    ],
)
def test_duplicate_names_are_refused_naming_them(tmp_path, swap, words):
    assert swap[0] in FOUR_BAR
    path = _write(tmp_path, FOUR_BAR.replace(*swap, 1))
    with pytest.raises(pm_dhj.ModelError) as info:
        pm_dhj.load(path)
    message = str(info.value)
    assert "\n" not in message and str(path) in message
    for word in words:
        assert word in message, message


def _chain(n, last_relative_to):
    links = "".join(
        f'<link name="l{i}"><pose relative_to="l{i + 1}">0.001 0 0 0 0 0</pose></link>'
        for i in range(n - 1)
    )
    links += (
        f'<link name="l{n - 1}"><pose relative_to="{last_relative_to}">0 0 1 0 0 0</pose></link>'
    )
    return f'<sdf version="1.7"><model name="chain"><static>true</static>{links}</model></sdf>'


def test_a_long_chain_of_relative_to_resolves_without_recursion(tmp_path):
    n = 1500
    sdf = read_sdf(_write(tmp_path, _chain(n, "__model__")))
    data = sdf.model.createData()
    pin.framesForwardKinematics(sdf.model, data, pin.neutral(sdf.model))
    first = data.oMf[sdf.model.getFrameId("l0")].translation
    assert np.allclose(first, [0.001 * (n - 1), 0.0, 1.0], rtol=1e-12)


def test_a_cycle_of_relative_to_names_its_frames(tmp_path):
    path = _write(tmp_path, _chain(1500, "l0"))
    with pytest.raises(pm_dhj.ModelError) as info:
        read_sdf(path)
    message = str(info.value)
    assert "\n" not in message and "cycle" in message and "l0 -> l1 -> " in message


@pytest.mark.parametrize(
    "dtd, use, words",
    [
        (
            '<!ENTITY ext SYSTEM "http://example.invalid/ext.xml">',
            "&ext;",
            ["external entity", "'ext'", "http://example.invalid/ext.xml", "refused"],
        ),
        ('<!ENTITY home "0 0 0 0 0 0">', "<pose>&home;</pose>", ["entities", "'home'", "refused"]),
    ],
)
def test_an_sdf_with_entities_is_refused_naming_them(tmp_path, dtd, use, words):
    """Nothing is fetched or expanded: an external entity is named, and an internal one is
    not silently read as an empty value (a pose would read as identity)."""
    text = FOUR_BAR.replace('<sdf version="1.7">', f'<!DOCTYPE sdf [{dtd}]>\n<sdf version="1.7">')
    text = text.replace('<link name="coupler">', f'<link name="coupler">{use}', 1)
    path = _write(tmp_path, text)
    with pytest.raises(pm_dhj.ModelError) as info:
        pm_dhj.load(path)
    message = str(info.value)
    assert "\n" not in message and str(path) in message
    for word in words:
        assert word in message, message


def test_a_frame_attached_to_nothing_is_refused(tmp_path):
    """(Its pose relative to a link: it was attached to the world, silently.)"""
    swap = (
        '<frame name="tip" attached_to="coupler"><pose>',
        '<frame name="tip" attached_to="nobody"><pose relative_to="coupler">',
    )
    assert swap[0] in FOUR_BAR
    path = _write(tmp_path, FOUR_BAR.replace(*swap))
    with pytest.raises(pm_dhj.ModelError, match="'nobody'"):
        read_sdf(path)


def test_two_floating_roots_get_two_free_joints(tmp_path):
    text = """\
    <sdf version="1.6"><model name="m">
      <link name="a"/><link name="b"><pose>0 0 1 0 0 0</pose></link>
    </model></sdf>
    """
    model = read_sdf(_write(tmp_path, text)).model
    assert [model.names[j] for j in range(1, model.njoints)] == ["root_joint", "b_root"]


@pytest.mark.parametrize("uri", ["ABSOLUTE", "../outside/secret.obj", "file://ABSOLUTE"])
def test_sdf_meshes_outside_the_model_folder_are_never_read(tmp_path, uri):
    """A page of the model may embed mesh bytes: an SDF's meshes are never read (the reader
    builds no visual geometry), so a mesh outside the model's folder cannot leak into it."""
    outside = tmp_path / "outside"
    outside.mkdir()
    secret = outside / "secret.obj"
    secret.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n# SECRET-BYTES-4711\n")
    folder = tmp_path / "model"
    folder.mkdir()
    visual = (
        '<visual name="v"><geometry><mesh><uri>'
        + uri.replace("ABSOLUTE", str(secret))
        + "</uri></mesh></geometry></visual>"
    )
    path = _write(
        folder, FOUR_BAR.replace('<link name="coupler">', f'<link name="coupler">{visual}')
    )
    (folder / "robot.pm.yaml").write_text(
        "platform: coupler\nmotion: joints\nactuated: [a]\n"
        "points: [{name: p, link: coupler, xyz: [0.1, 0.0, 0.0]}]\nselection: 'y@1'\n"
    )
    assert pm_dhj.load(path).visual_model is None
    page = tmp_path / "page.html"
    proc = run_cli("show", "--model", str(path), "--q", "0.1", "--html", str(page))
    assert "Traceback" not in proc.stderr
    shown = page.read_text() if page.exists() else ""
    assert "SECRET-BYTES-4711" not in shown + proc.stdout + proc.stderr


def test_a_made_name_that_collides_is_refused(tmp_path):
    """A universal joint 'u' makes 'u.axis2': a joint of that name in the file is refused."""
    text = """\
    <sdf version="1.6"><model name="m">
      <link name="base"/><link name="arm"/><link name="hand"/>
      <joint name="fix" type="fixed"><parent>world</parent><child>base</child></joint>
      <joint name="u" type="universal"><parent>base</parent><child>arm</child>
        <axis><xyz>1 0 0</xyz></axis><axis2><xyz>0 1 0</xyz></axis2></joint>
      <joint name="u.axis2" type="revolute"><parent>arm</parent><child>hand</child>
        <axis><xyz>0 0 1</xyz></axis></joint>
    </model></sdf>
    """
    with pytest.raises(pm_dhj.ModelError, match="'u.axis2'"):
        read_sdf(_write(tmp_path, text))


def test_a_frame_of_the_model_frame_moves_with_the_canonical_link(tmp_path):
    """SDF 1.7: the model frame is attached to the canonical link (here a floating one), so a
    <frame> attached to it is carried by that link's joint, not fixed in the world."""
    text = """\
    <sdf version="1.7"><model name="m" canonical_link="body">
      <link name="other"/><link name="body"><pose>0 0 1 0 0 0</pose></link>
      <joint name="j" type="revolute"><parent>body</parent><child>other</child>
        <axis><xyz>0 0 1</xyz></axis></joint>
      <frame name="marker"><pose>0.1 0 0 0 0 0</pose></frame>
    </model></sdf>
    """
    model = read_sdf(_write(tmp_path, text)).model
    frame = model.frames[model.getFrameId("marker")]
    assert model.names[frame.parentJoint] == "root_joint"
    bad = text.replace('canonical_link="body"', 'canonical_link="nobody"')
    with pytest.raises(pm_dhj.ModelError, match="canonical_link 'nobody'"):
        read_sdf(_write(tmp_path, bad))
