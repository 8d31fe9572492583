"""Bad model files give a ModelError naming the file and the element."""

import pytest

from pm_dhj.core.errors import ModelError
from pm_dhj.model import BUNDLED_MODEL, load
from tests.helpers import GEPETTO, needs_gepetto, run_cli

TEXT = BUNDLED_MODEL.read_text()


def write(tmp_path, text, name="bad.urdf"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "old, new, message",
    [
        ("</robot>", "", "malformed XML"),
        (
            '<pm:frame link="rod_2"',
            '<pm:frame link="rod_9"',
            "loop 'sph_2' names 'rod_9', which is no link",
        ),
        (
            '<pm:actuated joint="slider_3"/>',
            '<pm:actuated joint="slider_x"/>',
            "actuated joint 'slider_x' does not exist",
        ),
        ('motion="TyTzRxRy"', 'motion="TyTzRq"', "motion type 'TyTzRq'"),
        (
            '<pm:loop name="sph_2" type="spherical">',
            '<pm:loop name="sph_2" type="rigid">',
            "mobility at the home",
        ),
        (
            '<pm:loop name="sph_2" type="spherical">',
            '<pm:loop name="sph_2" type="ball">',
            "type 'ball'",
        ),
        (
            '<pm:point name="B1" link="platform" xyz="0.2 0 0"/>',
            '<pm:point name="B1" link="platform" xyz="0.2 nan 0.0"/>',
            "xyz='0.2 nan 0.0'",
        ),
        (
            '<joint name="u_1_x" type="revolute">',
            '<joint name="u_1_x" type="revolute"><parent link="ghost"/>',
            "joint 'u_1_x' names parent link 'ghost'",
        ),
    ],
)
def test_bad_model_names_file_and_element(tmp_path, old, new, message):
    assert old in TEXT
    path = write(tmp_path, TEXT.replace(old, new, 1))
    with pytest.raises(ModelError) as info:
        load(path)
    assert str(path) in str(info.value) and message in str(info.value)


def test_missing_file_and_missing_declaration(tmp_path):
    with pytest.raises(ModelError, match="cannot read"):
        load(tmp_path / "nope.urdf")
    plain = write(tmp_path, '<robot name="r"><link name="a"/></robot>')
    with pytest.raises(ModelError, match="no closed-loop declaration"):
        load(plain)


def test_cli_info_on_bad_file_prints_one_line(tmp_path):
    path = write(
        tmp_path, TEXT.replace('<pm:actuated joint="slider_3"/>', '<pm:actuated joint="nope"/>')
    )
    proc = run_cli("info", path)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.strip().count("\n") == 0 and "'nope' does not exist" in proc.stderr


def test_gepetto_yaml_errors(tmp_path):
    (tmp_path / "robot.urdf").write_text('<robot name="r"><link name="a"/></robot>')
    (tmp_path / "robot.yaml").write_text("closed_loop: [['a', 'b']]\ntype: ['9d']\nname_mot: []\n")
    with pytest.raises(ModelError, match="type 3d or 6d"):
        load(tmp_path / "robot.urdf")
    (tmp_path / "robot.yaml").write_text("closed_loop: [['a', 'b'\n")
    with pytest.raises(ModelError, match=r"robot.yaml:\d+: malformed YAML"):
        load(tmp_path / "robot.urdf")


def _five_bar_with_sidecar(tmp_path, sidecar_text):
    import shutil


    for name in ("robot.urdf", "robot.yaml"):
        shutil.copy(GEPETTO / "5bar_linkage" / name, tmp_path / name)
    (tmp_path / "robot.pm.yaml").write_text(sidecar_text)
    return tmp_path / "robot.urdf"


@needs_gepetto
def test_a_yaml_alias_bomb_is_refused_at_once(tmp_path):
    import time

    lines, previous = ['a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]'], "a"
    for name in "bcdefghi":
        lines.append(f"{name}: &{name} [" + ",".join([f"*{previous}"] * 9) + "]")
        previous = name
    lines.append("platform: link\nmotion: TxTz\npoints: [*i]")
    path = _five_bar_with_sidecar(tmp_path, "\n".join(lines) + "\n")
    start = time.monotonic()
    proc = run_cli("info", path)
    assert time.monotonic() - start < 30
    assert proc.returncode == 2 and "more than 100,000 values once its aliases" in proc.stderr
    assert len(proc.stderr) < 400


@needs_gepetto
def test_a_huge_yaml_is_refused_and_long_values_are_cut_in_messages(tmp_path):
    path = _five_bar_with_sidecar(tmp_path, "platform: x\n" + "#" * (2 << 20) + "\n")
    with pytest.raises(ModelError, match="bytes; a task YAML is at most"):
        load(path)
    long_name = "p" * 50_000
    path = _five_bar_with_sidecar(
        tmp_path, f"platform: link\nmotion: TxTz\npoints: [{{name: {long_name}, xyz: [0, 0]}}]\n"
    )
    with pytest.raises(ModelError) as info:
        load(path)
    assert len(str(info.value)) <= 2000 and "characters)" in str(info.value)


def _with_doctype(doctype, before_first_link=""):
    start, link = TEXT.index("<robot"), TEXT.index("<link ")
    return TEXT[:start] + doctype + "\n" + TEXT[start:link] + before_first_link + TEXT[link:]


@pytest.mark.parametrize(
    "doctype, use, words",
    [
        # used in the text: yourdfpy logged 3 lines, then "links form 0 trees ... a cycle"
        ('<!ENTITY secret SYSTEM "{secret}">', "&secret;", ["external entity 'secret'"]),
        ('<!ENTITY web SYSTEM "http://example.invalid/x">', "&web;", ["'web'", "http://"]),
        ('<!ENTITY secret SYSTEM "{secret}">', "", ["external entity 'secret'"]),  # unused
        ('<!ENTITY secret SYSTEM "{secret}">', '<link name="&secret;"/>', ["'secret'"]),
    ],
)
def test_an_external_entity_is_named_and_refused_in_one_line(tmp_path, doctype, use, words):
    """Issue 34 item 22: nothing is fetched, nothing else is printed, and the one line says
    what the file has (an external entity, by name), not a wrong diagnosis."""
    secret = tmp_path / "secret.txt"
    secret.write_text("MARKER-7f3c")
    text = _with_doctype("<!DOCTYPE robot [" + doctype.format(secret=secret.as_uri()) + "]>", use)
    path = write(tmp_path, text)
    with pytest.raises(ModelError) as info:
        load(path)
    message = str(info.value)
    for word in [str(path), "refused", *words]:
        assert word in message, message
    proc = run_cli("info", str(path))
    assert proc.returncode == 2 and proc.stdout == "", proc
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and "refused" in lines[0], proc.stderr
    assert "MARKER-7f3c" not in proc.stderr + message


def test_an_external_dtd_is_refused(tmp_path):
    path = write(tmp_path, _with_doctype('<!DOCTYPE robot SYSTEM "http://example.invalid/r.dtd">'))
    with pytest.raises(ModelError, match="external DTD 'http://example.invalid/r.dtd'"):
        load(path)
