"""Every reader says one thing for a loop that names a frame its file lacks (or closes nothing).

One small file of our own per format (``pm:`` URDF, Gepetto URDF + YAML, MJCF, SDF), each a
two-link chain closed by a loop onto ``ghost``: each load is a ModelError in the wording of
:func:`pm_dhj.formats.loops.unknown_frame`, naming the file, the loop and the frame, and
listing the names the file does have.
"""

import re

import pytest

from pm_dhj import load
from pm_dhj.core.errors import ModelError

LINK = """  <link name="{name}">
    <inertial><mass value="1"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
"""

CHAIN = (
    '<?xml version="1.0"?>\n<robot name="chain" xmlns:pm="https://github.com/pm-dhj/closed-loop-urdf">\n'
    + "".join(LINK.format(name=n) for n in ("base", "arm", "tip"))
    + """  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="arm"/><child link="tip"/><origin xyz="0.1 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
{extension}</robot>
"""
)

PM_LOOP = """  <pm:parallel_manipulator>
    <pm:actuated joint="j1"/>
    <pm:loop name="close" type="spherical">
      <pm:frame link="tip" xyz="0.1 0 0"/>
      <pm:frame link="ghost"/>
    </pm:loop>
  </pm:parallel_manipulator>
"""

MJCF = """<mujoco model="chain">
  <worldbody>
    <body name="arm">
      <joint name="j1" type="hinge" axis="0 0 1"/>
      <geom type="sphere" size="0.01"/>
      <body name="tip" pos="0.1 0 0">
        <joint name="j2" type="hinge" axis="0 0 1"/>
        <geom type="sphere" size="0.01"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect name="close" body1="tip" body2="ghost" anchor="0.1 0 0"/>
  </equality>
  <actuator><motor joint="j1"/></actuator>
</mujoco>
"""

SDF = """<?xml version="1.0"?>
<sdf version="1.7">
  <model name="chain">
    <link name="base"/>
    <link name="arm"/>
    <link name="tip"><pose>0.1 0 0 0 0 0</pose></link>
    <joint name="j1" type="revolute">
      <parent>base</parent><child>arm</child><axis><xyz>0 0 1</xyz></axis>
    </joint>
    <joint name="j2" type="revolute">
      <parent>arm</parent><child>tip</child><axis><xyz>0 0 1</xyz></axis>
    </joint>
    <joint name="close" type="ball">
      <parent>ghost</parent><child>tip</child>
    </joint>
  </model>
</sdf>
"""


def _urdf(folder):
    path = folder / "chain.urdf"
    path.write_text(CHAIN.format(extension=PM_LOOP))
    return path, "close"


def _gepetto(folder):
    path = folder / "chain.urdf"
    path.write_text(CHAIN.format(extension=""))
    (folder / "chain.yaml").write_text(
        "closed_loop:\n  - [tip, ghost]\ntype: [3d]\nname_mot: [j1]\n"
    )
    return path, "loop_1"


def _mjcf(folder):
    path = folder / "chain.xml"
    path.write_text(MJCF)
    return path, "close"


def _sdf(folder):
    path = folder / "chain.sdf"
    path.write_text(SDF)
    return path, "close"


@pytest.mark.parametrize("write", [_urdf, _gepetto, _mjcf, _sdf], ids=lambda f: f.__name__[1:])
def test_a_loop_naming_an_unknown_frame_reads_alike_in_every_format(tmp_path, write):
    path, loop = write(tmp_path)
    with pytest.raises(ModelError) as caught:
        load(path)
    message = str(caught.value)
    wording = (
        rf"{re.escape(str(path))}: loop '{loop}' names 'ghost', which is no "
        r"(link or joint|body|link) of the model \(known: (?P<known>[^)]*)\)"
    )
    found = re.fullmatch(wording, message)
    assert found is not None, message
    known = found.group("known").split(", ")
    assert {"arm", "tip"} <= set(known) and "ghost" not in known


def _urdf_one_body(folder):
    path = folder / "chain.urdf"
    path.write_text(CHAIN.format(extension=PM_LOOP.replace('link="ghost"', 'link="tip"')))
    return path, "close"


def _gepetto_one_body(folder):
    path, _ = _gepetto(folder)
    (folder / "chain.yaml").write_text("closed_loop:\n  - [tip, tip]\ntype: [3d]\nname_mot: [j1]\n")
    return path, "loop_1"


def _sdf_one_body(folder):
    path = folder / "chain.sdf"
    path.write_text(SDF.replace("<parent>ghost</parent>", "<parent>tip</parent>"))
    return path, "close"


@pytest.mark.parametrize(
    "write", [_urdf_one_body, _gepetto_one_body, _sdf_one_body], ids=lambda f: f.__name__[1:]
)
def test_a_loop_on_one_body_reads_alike_in_every_format(tmp_path, write):
    path, loop = write(tmp_path)
    with pytest.raises(ModelError) as caught:
        load(path)
    assert str(caught.value) == (
        f"{path}: loop '{loop}' joins two frames on the same body; it closes nothing"
    )
