"""The standard URDF part is read and validated by yourdfpy: broken trees are one-line errors."""

import pytest
import yourdfpy

from pm_dhj.errors import ModelError
from pm_dhj.model import BUNDLED_MODEL, load
from pm_dhj.model.generator import pm_3prs_urdf

TEXT = BUNDLED_MODEL.read_text()


@pytest.mark.parametrize(
    "old, new, message",
    [
        ('<parent link="carriage_1"/>', "", r"joint 'u_1_x' has no <parent"),
        (
            '<parent link="carriage_1"/>',
            '<parent link="nowhere"/>',
            "parent link 'nowhere'.*dangling",
        ),
        ('<child link="rod_2"/>', '<child link="rod_x"/>', "child link 'rod_x'"),
        (
            '<link name="platform">',
            '<link name="orphan"/>\n  <link name="platform">',
            "2 trees.*orphan",
        ),
        ('<child link="rod_4"/>', '<child link="rod_2"/>', "'rod_2' is the child of two joints"),
        ('type="prismatic"', 'type="sliding"', "yourdfpy.*type"),
    ],
)
def test_a_broken_tree_is_a_model_error_naming_it(tmp_path, old, new, message):
    assert old in TEXT
    path = tmp_path / "broken.urdf"
    path.write_text(TEXT.replace(old, new, 1))
    with pytest.raises(ModelError, match=message) as info:
        load(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def test_generated_urdf_is_yourdfpys_and_valid(tmp_path):
    path = tmp_path / "m.urdf"
    path.write_text(pm_3prs_urdf(ra=0.15))
    urdf = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
    assert urdf.validate()
    names = {j.name for j in urdf.robot.joints}
    assert {"platform_joint", "slider_1", "r_3"} <= names
    assert load(path).mobility == 3
