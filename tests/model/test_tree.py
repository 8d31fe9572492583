"""The standard URDF part is read and validated by yourdfpy: broken trees are one-line errors."""

import pytest
import yourdfpy

from pm_dhj.core.errors import ModelError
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
        ('type="prismatic"', 'type="sliding"', "invalid URDF.*type 'sliding'"),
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


# --- our validation (no yourdfpy import) against yourdfpy's own, file by file -------------

import glob  # noqa: E402
import re  # noqa: E402

from lxml import etree  # noqa: E402

from pm_dhj.formats.urdf_tree import check_standard_part, read_standard_part  # noqa: E402
from tests.helpers import ROOT  # noqa: E402

FILES = sorted(glob.glob(str(ROOT / "models" / "**" / "*.urdf"), recursive=True)) + sorted(
    glob.glob(str(ROOT / "tests" / "data" / "**" / "*.urdf"), recursive=True)
)
MUTATIONS = [
    ('<origin xyz="', '<origin xyz="a '),  # not a number
    ('type="prismatic"', 'type=""'),
    ('type="prismatic"', ""),  # no type: an incomplete joint (a warning)
    ('lower="', 'lower="x'),
    ('lower="', 'upper_="'),  # a prismatic limit without lower: a warning
    ('effort="', 'effort_="'),
    ('<link name="platform">', "<link>"),
    ('<robot name="', '<robot name_="'),
    ('<box size="', '<box size="x '),
    ("<box ", "<capsule "),
    ('<cylinder radius="', '<cylinder radius_="'),
    ('<mass value="', '<mass value="kg'),
    ('<inertia ixx="', '<inertia ixx="1 '),
    ('<axis xyz="', '<axis xyz="q '),
    ('<color rgba="', '<color rgba="red '),
]


def _verdicts(path):
    """(error or None, sorted warnings) by yourdfpy and by :func:`check_standard_part`."""
    tree = etree.parse(str(path), etree.XMLParser(remove_comments=True, resolve_entities=False))
    out = []
    for check in (
        lambda: read_standard_part(path, tree)[1],
        lambda: check_standard_part(path, tree),
    ):
        try:
            warnings = check()
        except ModelError:
            out.append(("error", []))
        else:
            # "yourdfpy: URDFIncompleteError: ..." and "URDF: ...": the finding itself
            out.append((None, sorted(re.sub(r"^\w+: (URDF\w*Error: )?", "", w) for w in warnings)))
    return out


@pytest.mark.parametrize("path", FILES, ids=[str(p).split("/")[-1] for p in FILES])
def test_our_validation_agrees_with_yourdfpy_on_every_urdf_of_the_repository(path):
    ours, theirs = _verdicts(path)[1], _verdicts(path)[0]
    assert ours == theirs


@pytest.mark.parametrize("old, new", MUTATIONS)
def test_our_validation_agrees_with_yourdfpy_on_broken_files(tmp_path, old, new):
    source = TEXT
    for candidate in FILES:  # the first repository file that has the element
        text = open(candidate).read()
        if old in text:
            source = text
            break
    assert old in source, old
    path = tmp_path / "m.urdf"
    path.write_text(source.replace(old, new, 1))
    theirs, ours = _verdicts(path)
    assert ours == theirs
    if theirs[0] is None:
        assert theirs[1], "a mutation that neither refuses nor warns tests nothing"


@pytest.mark.parametrize("attribute", ["xyz", "rpy"])
def test_an_origin_of_four_numbers_is_refused_where_yourdfpy_drops_one(tmp_path, attribute):
    """Where we are stricter than yourdfpy: its origin keeps the first three numbers of four
    (urdfdom, which builds the model, refuses them with a message on stderr)."""
    path = tmp_path / "m.urdf"
    path.write_text(TEXT.replace(f'{attribute}="', f'{attribute}="0 ', 1))
    theirs, ours = _verdicts(path)
    assert theirs[0] is None and ours[0] == "error"
    with pytest.raises(ModelError, match=rf"{path}:\d+: invalid URDF: <origin {attribute}="):
        load(path)


def test_validating_a_users_urdf_imports_neither_yourdfpy_nor_trimesh_nor_scipy(tmp_path):
    """``load`` validated a user's file with yourdfpy, which imports trimesh and SciPy: about
    1 s of a 1.5 s ``pm-dhj jacobian``."""
    import subprocess
    import sys

    path = tmp_path / "mine.urdf"
    path.write_text(TEXT)
    code = (
        "import sys, pm_dhj; pm_dhj.load(sys.argv[1]);"
        "print(sorted(m for m in ('yourdfpy', 'trimesh', 'scipy') if m in sys.modules))"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code, str(path)], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"
