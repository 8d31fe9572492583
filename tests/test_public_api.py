"""The public names of ``pm_dhj`` and ``pm_dhj.reports``: each resolves, lazily (issue 31).

Both packages list their names in an ``__init__.pyi`` stub that ``lazy_loader.attach_stub``
reads at import time and type checkers read as the interface; the names are imported on first
use, so that ``import pm_dhj`` loads neither Pinocchio nor Matplotlib.
"""

import ast
import importlib
import subprocess
import sys

import pytest

import pm_dhj
import pm_dhj.reports
import pm_dhj.viz
from tests.helpers import ROOT

LAZY = ("pm_dhj", "pm_dhj.reports", "pm_dhj.viz")


def _stub(package):
    """``(submodules, {name: module it comes from}, __all__)`` as the stub declares them."""
    path = ROOT / package.replace(".", "/") / "__init__.pyi"
    tree = ast.parse(path.read_text())
    submodules, names, listed = set(), {}, None
    for node in tree.body:
        if isinstance(node, ast.ImportFrom) and node.module is None:
            submodules |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            names |= {a.name: f"{package}.{node.module}" for a in node.names}
        elif isinstance(node, ast.Assign) and ast.unparse(node.targets[0]) == "__all__":
            listed = ast.literal_eval(node.value)
    return submodules, names, listed


@pytest.mark.parametrize("package", LAZY)
def test_the_stub_and_the_package_list_the_same_names(package):
    module = importlib.import_module(package)
    submodules, names, listed = _stub(package)
    assert sorted(module.__all__) == sorted(listed) == sorted(names)
    assert set(module.__all__) | submodules <= set(dir(module))


@pytest.mark.parametrize("package", LAZY)
def test_every_public_name_resolves_to_the_object_of_its_module(package):
    module = importlib.import_module(package)
    _, names, _ = _stub(package)
    for name in module.__all__:
        value = getattr(module, name)
        assert value is getattr(importlib.import_module(names[name]), name), name
    with pytest.raises(AttributeError):
        module.no_such_name  # noqa: B018


def test_the_names_users_know_are_where_the_docs_say():
    """``pm_dhj.ClosedLoopModel`` is the model stage's (whichever module defines it), the engines
    and the kinematic state theirs, the errors core's."""
    import pm_dhj.core.errors
    import pm_dhj.engines
    import pm_dhj.kinematics
    import pm_dhj.model

    assert pm_dhj.ClosedLoopModel is pm_dhj.model.ClosedLoopModel
    assert pm_dhj.load is pm_dhj.model.load
    for name in ("Engine", "Pm2PUS2PRS", "SerialArm"):
        assert getattr(pm_dhj, name) is getattr(pm_dhj.engines, name)
    assert pm_dhj.KinematicState is pm_dhj.kinematics.KinematicState
    assert pm_dhj.InputError is pm_dhj.core.errors.InputError is pm_dhj.errors.InputError


def test_every_sub_package_and_helper_module_is_an_attribute():
    submodules, _, _ = _stub("pm_dhj")
    on_disk = {p.name for p in (ROOT / "pm_dhj").iterdir() if any(p.glob("*.py"))}
    on_disk |= {p.stem for p in (ROOT / "pm_dhj").glob("*.py") if p.stem != "__init__"}
    assert submodules == on_disk - {"models"}
    for name in sorted(submodules - {"cli"}):  # the CLI is tested by its own tests
        assert getattr(pm_dhj, name) is importlib.import_module(f"pm_dhj.{name}")


def test_the_reports_names_resolve_from_the_top_package():
    """``import pm_dhj; pm_dhj.reports.write_...`` and ``from pm_dhj.reports import X``: the
    reports' writers, whose modules ``import pm_dhj.reports`` did not import."""
    from pm_dhj.reports import write_joint_outputs, write_pareto_outputs

    assert write_joint_outputs.__module__ == "pm_dhj.reports.joint_sweep_report"
    assert pm_dhj.reports.write_pareto_outputs is write_pareto_outputs
    assert pm_dhj.reports.design_report.write_outputs.__module__ == "pm_dhj.reports.design_report"
    assert pm_dhj.reports.optimize_report.write_outputs is not pm_dhj.reports.write_outputs


def _loaded(code):
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


HEAVY = "('pinocchio', 'matplotlib', 'meshcat')"


@pytest.mark.parametrize(
    "statement",
    [
        "import pm_dhj",
        "import pm_dhj; pm_dhj.reports; pm_dhj.viz",
        "import pm_dhj.reports, pm_dhj.viz",
        "from pm_dhj import InputError, MotionType, __version__",
    ],
)
def test_importing_the_packages_loads_no_heavy_module(statement):
    code = f"import sys; {statement}; print(sorted(m for m in {HEAVY} if m in sys.modules))"
    assert _loaded(code) == "[]"


def test_a_name_loads_what_it_needs_on_first_use():
    """The lazy names are real imports, not stand-ins: the first use loads the module."""
    code = (
        "import sys, pm_dhj; pm_dhj.reports.plot_maps; "
        "print('matplotlib' in sys.modules, 'pm_dhj.reports.sweep_report' in sys.modules)"
    )
    assert _loaded(code) == "True True"
