"""Messages about a model's joints and motion: a list of joints is never cut silently, and
``info`` names a ``motion: joints`` task as such."""

import json
import re

import pinocchio as pin
import pytest

import pm_dhj
from pm_dhj.core.errors import ModelError
from pm_dhj.model.registry import MECHANISMS
from tests.helpers import DATA, run_cli

RPR = DATA / "planar" / "pm_3rpr.urdf"


@pytest.mark.parametrize("tag", ["locked", "actuated"])
def test_an_unknown_joint_lists_every_joint_or_says_how_many_more(tmp_path, tag):
    """The bundled Delta has 19 joints: the list says how many it leaves out."""
    source = MECHANISMS["delta"].urdf
    text = source.read_text().replace(
        '<pm:actuated joint="arm_1"/>', f'<pm:actuated joint="arm_1"/><pm:{tag} joint="nope"/>'
    )
    path = tmp_path / "unknown.urdf"
    path.write_text(text)
    with pytest.raises(ModelError) as info:
        pm_dhj.load(path)
    message = str(info.value)
    assert "'nope' does not exist" in message
    names = list(pin.buildModelFromUrdf(str(source)).names[1:])
    assert len(names) > 12
    listed = message.split("(joints: ", 1)[1].rstrip(")")
    shown = [n for n in re.split(r", ", listed) if not n.startswith("...")]
    more = re.search(r"and (\d+) more", listed)
    assert len(shown) + (int(more.group(1)) if more else 0) == len(names)
    assert shown == names[: len(shown)]


def test_info_names_a_joint_space_motion(tmp_path):
    path = tmp_path / "joints.urdf"
    path.write_text(RPR.read_text().replace('motion="TxTyRz"', 'motion="joints"'))
    proc = run_cli("info", str(path))
    assert proc.returncode == 0, proc.stderr
    assert "motion joints" in proc.stdout and "motion None" not in proc.stdout
    record = json.loads(run_cli("info", str(path), "--json").stdout)
    assert record["motion"] == "joints"
