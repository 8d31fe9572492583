"""An installed pm_dhj works from any folder (issue 34, item 12): the wheel ships the bundled
models (``models/`` at the repository's top level, ``pm_dhj/models`` in the package), and both a
wheel and an editable install run the README's first command.

The installs go into fresh virtual environments that see the test interpreter's packages (the
dependencies) through a ``.pth`` line, without network and without the checkout on the path.
They are skipped only where a wheel cannot be built here (no setuptools >= 70.1 or wheel in the
test environment)."""

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers import ROOT

POSE = "y=0,z=150mm,rx=20deg,ry=-30deg"
SOURCES = ("pyproject.toml", "README.md", "LICENSE", "pm_dhj", "models")


def _can_build():
    """Why a wheel cannot be built without build isolation here, or "" if it can."""
    try:
        import setuptools
    except ImportError:
        return "setuptools is not installed"
    major, minor = (int(p) for p in setuptools.__version__.split(".")[:2])
    if (major, minor) < (70, 1):
        try:
            import wheel  # noqa: F401 - setuptools < 70.1 builds wheels with it
        except ImportError:
            return f"setuptools {setuptools.__version__} without the wheel package"
    if (major, minor) < (68, 0):
        return f"setuptools {setuptools.__version__} < 68 (pyproject.toml's build requirement)"
    return ""


def _run(cmd, cwd, timeout=120):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    proc = subprocess.run(
        [str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout
    )
    assert proc.returncode == 0, f"{cmd}: {proc.stdout[-1500:]}\n{proc.stderr[-1500:]}"
    return proc


def _source_copy(tmp_path):
    """The files a build reads, copied (the build's egg-info and build/ stay out of the repo)."""
    src = tmp_path / "src"
    src.mkdir()
    for name in SOURCES:
        item = ROOT / name
        if item.is_dir():
            shutil.copytree(item, src / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(item, src / name)
    return src


def _venv(path):
    """A fresh venv that sees the test interpreter's packages (the dependencies) after its own,
    as path lines in a ``.pth`` (:func:`_dependency_paths`)."""
    _run([sys.executable, "-m", "venv", "--without-pip", path], cwd=path.parent)
    python = path / "bin" / "python"
    purelib = _run(
        [python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], path.parent
    ).stdout.strip()
    Path(purelib, "zz_test_deps.pth").write_text("".join(f"{p}\n" for p in _dependency_paths()))
    return python


def _dependency_paths():
    """The test interpreter's import folders (its site-packages and what their ``.pth`` files
    add, such as Pinocchio's), without the checkout or any other folder holding a pm_dhj."""
    out = []
    for entry in sys.path:
        path = Path(entry or ".").resolve()
        if path.is_dir() and not (path / "pm_dhj").exists() and str(path) not in out:
            out.append(str(path))
    return out


def _pip(python, *args, cwd):
    # the test interpreter's pip, installing into the new environment
    return _run([sys.executable, "-m", "pip", "--python", python, *args], cwd=cwd, timeout=180)


def _jacobian_from(python, folder):
    """``pm-dhj jacobian --pose POSE --json`` run by ``python``'s console script in ``folder``,
    and the folder of the bundled URDFs that installation uses."""
    script = Path(python).parent / "pm-dhj"
    out = _run([script, "jacobian", "--pose", POSE, "--json"], cwd=folder).stdout
    code = "from pm_dhj.formats.bundled import MODELS_DIR; print(MODELS_DIR)"
    models = _run([python, "-c", code], cwd=folder).stdout.strip()
    return json.loads(out), Path(models)


def _checkout_cond():
    """cond(J_dh) at the pose from the checkout, in this process."""
    from tests.helpers import run_cli

    proc = run_cli("jacobian", "--pose", POSE, "--json")
    assert proc.returncode == 0, proc.stderr
    return float(json.loads(proc.stdout)["cond_Jdh"])


def test_every_package_folder_is_listed_for_the_wheel():
    tomllib = pytest.importorskip("tomllib")
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    found = {
        ".".join(p.parent.relative_to(ROOT).parts)
        for p in (ROOT / "pm_dhj").rglob("__init__.py")
        if "__pycache__" not in p.parts
    }
    assert set(config["packages"]) == found | {"pm_dhj.models"}
    assert config["package-dir"] == {"pm_dhj.models": "models"}
    shipped = config["package-data"]["pm_dhj.models"]
    for model in (ROOT / "models").rglob("*"):
        if model.is_file():
            rel = model.relative_to(ROOT / "models")
            assert any(rel.match(pattern) for pattern in shipped), rel


@pytest.mark.skipif(bool(_can_build()), reason=f"cannot build a wheel here: {_can_build()}")
@pytest.mark.parametrize("editable", [False, True], ids=["wheel", "editable"])
def test_an_installed_pm_dhj_runs_the_readme_command_from_another_folder(tmp_path, editable):
    src = _source_copy(tmp_path)
    python = _venv(tmp_path / "venv")
    if editable:
        _pip(python, "install", "--no-deps", "--no-build-isolation", "-e", src, cwd=tmp_path)
    else:
        wheels = tmp_path / "wheels"
        _run(
            [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", src]
            + ["-w", wheels],
            cwd=tmp_path,
            timeout=180,
        )
        (wheel,) = wheels.glob("pm_dhj-*.whl")
        shutil.rmtree(src)  # the installed wheel alone: no checkout to fall back on
        _pip(python, "install", "--no-deps", wheel, cwd=tmp_path)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    report, models = _jacobian_from(python, elsewhere)
    assert report["status"] == "ok"
    assert math.isclose(float(report["cond_Jdh"]), _checkout_cond(), rel_tol=1e-9)
    if editable:  # the checkout's top-level models/
        assert models == src / "models" / "urdf"
    else:  # shipped in the package
        assert models.is_relative_to(tmp_path / "venv") and models.parts[-3:] == (
            "pm_dhj",
            "models",
            "urdf",
        )
