"""A FIFO (or another special file) where a model or one of its side files should be is
refused in one line naming it, never waited on (adversarial round 4, item 13): the Gepetto
``robot.yaml``, the ``.pm.yaml`` sidecar of a URDF or xacro, ``task=``, the model itself, and
what a xacro reads (``<xacro:include>``, ``xacro.load_yaml``).
Every check runs in a child process with a time bound, so that a regression fails instead of
hanging the test run."""

import json
import os
import shutil
import subprocess
import sys
import textwrap

import pytest

from tests.helpers import GEPETTO, ROOT

pytestmark = pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")

TIMEOUT_S = 30


def _five_bar(folder):
    for name in ("robot.urdf", "robot.yaml"):
        shutil.copy(GEPETTO / "5bar_linkage" / name, folder / name)
    return folder / "robot.urdf"


def _child(args, cwd):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    try:
        return subprocess.run(
            [sys.executable, *args],
            capture_output=True,
            text=True,
            timeout=TIMEOUT_S,
            cwd=cwd,
            env=env,
        )
    except subprocess.TimeoutExpired:  # the child is killed by run()
        pytest.fail(f"{args} hung on a FIFO for {TIMEOUT_S} s")


def test_info_refuses_a_gepetto_robot_yaml_that_is_a_fifo(tmp_path):
    urdf = _five_bar(tmp_path)
    (tmp_path / "robot.yaml").unlink()
    os.mkfifo(tmp_path / "robot.yaml")
    proc = _child(["-m", "pm_dhj.cli", "info", str(urdf)], tmp_path)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert "robot.yaml" in lines[0] and "not a regular file" in lines[0], lines[0]


def test_every_side_file_and_the_model_refuse_a_fifo(tmp_path):
    five = tmp_path / "five"
    five.mkdir()
    _five_bar(five)
    os.mkfifo(five / "robot.pm.yaml")  # the URDF's task sidecar
    xacro = tmp_path / "xacro"
    xacro.mkdir()
    shutil.copy(ROOT / "models" / "xacro" / "pm_2pus_2prs.urdf.xacro", xacro)
    os.mkfifo(xacro / "pm_2pus_2prs.pm.yaml")  # the xacro's task sidecar
    plain = tmp_path / "plain"
    plain.mkdir()
    _five_bar(plain)
    os.mkfifo(plain / "task.yaml")
    os.mkfifo(plain / "pipe.urdf")
    for name, line in (
        ("include", '<xacro:include filename="inc.xacro"/><link name="a"/>'),
        ("yaml", '<xacro:property name="d" value="${xacro.load_yaml(\'y.yaml\')}"/>'
         '<link name="${d}"/>'),
    ):
        (plain / f"{name}.urdf.xacro").write_text(
            '<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">' + line + "</robot>"
        )
    os.mkfifo(plain / "inc.xacro")
    os.mkfifo(plain / "y.yaml")
    script = textwrap.dedent(
        f"""
        import json
        import pm_dhj
        from pm_dhj.core.errors import PmDhjError

        cases = {{
            "sidecar": dict(model={str(five / "robot.urdf")!r}),
            "xacro_sidecar": dict(model={str(xacro / "pm_2pus_2prs.urdf.xacro")!r}),
            "task": dict(model={str(plain / "robot.urdf")!r}, task={str(plain / "task.yaml")!r}),
            "model": dict(model={str(plain / "pipe.urdf")!r}),
            "xacro_include": dict(model={str(plain / "include.urdf.xacro")!r}),
            "xacro_yaml": dict(model={str(plain / "yaml.urdf.xacro")!r}),
        }}
        out = {{}}
        for name, kwargs in cases.items():
            try:
                pm_dhj.load(**kwargs)
                out[name] = ["loaded", "", None]
            except PmDhjError as exc:
                out[name] = [type(exc).__name__, str(exc), getattr(exc, "param", None)]
        print(json.dumps(out))
        """
    )
    proc = _child(["-c", script], tmp_path)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["sidecar"][0] == "ModelError" and "robot.pm.yaml" in out["sidecar"][1]
    assert out["xacro_sidecar"][0] == "ModelError"
    assert "pm_2pus_2prs.pm.yaml" in out["xacro_sidecar"][1]
    assert out["task"][0] == "InputError" and out["task"][2] == "task"
    assert out["task"][1].startswith("task='") and "task.yaml" in out["task"][1]
    assert out["model"][0] == "ModelError" and "pipe.urdf" in out["model"][1]
    assert out["xacro_include"][0] == "ModelError" and "inc.xacro" in out["xacro_include"][1]
    assert out["xacro_yaml"][0] == "ModelError" and "y.yaml" in out["xacro_yaml"][1]
    for name in out:
        assert "not a regular file" in out[name][1], (name, out[name])
