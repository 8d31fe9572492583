"""The shape of the code: layers of sub-packages, every arrow down, no cycle (import-linter)."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers import ROOT

PACKAGE = ROOT / "pm_dhj"
LAYERS = (
    "core",
    "mechanism",
    "kinematics",
    "engines",
    "build",
    "formats",
    "model",
    "io",
    "dhj",
    "differentiation",
    "study",
    "reports",
    "viz",
    "cli",
)
"""Sub-packages from the bottom up (docs/guide/overview.md): a package imports only packages
below it. pyproject.toml's import-linter ``layers`` contract lists them top first."""
STAGES = LAYERS
HEAVY = {
    "matplotlib": "plots: the reports package and the viewer's colour scale",
    "meshcat": "the viewer",
    "dask": "optimize --dask",
    "distributed": "optimize --dask",
    "pymoo": "NSGA-II",
    "yourdfpy": "validating a user's URDF, writing a generated one (it imports trimesh)",
    "trimesh": "through yourdfpy",
    "scipy.sparse": "the tests' reference for the limbs' connected components only",
    "scipy.linalg": "one error message's pivoted QR",
    "scipy.optimize": "design optimization, the optimal characteristic length",
    "scipy.spatial": "the tests' reference for rotations only",
    "xacro": "a .xacro model",
    "yaml": "a YAML task or loop file",
    "tqdm": "progress bars of long work",
    "pyarrow": "the sweep's CSV writer (number columns to text)",
}
"""Modules that are slow to import or optional: imported only inside the function that needs
them (with a comment saying so), never by ``import pm_dhj`` or a stage's package."""
LAZY_OK = tuple(HEAVY)


def module_name(path):
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules():
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def inner_imports():
    """``(module, line, statement)`` of every import inside a function of pm_dhj."""
    inner = []
    for name, path in modules().items():
        tree = ast.parse(path.read_text(), str(path))
        for func in (
            n for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))
        ):
            for node in ast.walk(func):
                if isinstance(node, (ast.Import, ast.ImportFrom)):
                    inner.append((name, node.lineno, ast.unparse(node)))
    return inner


def lint_imports(cwd, *args):
    """Run import-linter's ``lint-imports`` (without its cache: a stale cache once hid a new
    package) on the configuration found in ``cwd``."""
    code = (
        "import sys; from importlinter.cli import lint_imports_command; "
        "sys.argv = ['lint-imports', *sys.argv[1:]]; lint_imports_command()"
    )
    return subprocess.run(
        [sys.executable, "-c", code, "--no-cache", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
    )


def _importlinter_config():
    import tomllib  # Python >= 3.11; the tests that call this skip on 3.10

    return tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]


def test_import_contracts_hold():
    """Every arrow points down and no import cycle, ``TYPE_CHECKING`` imports and imports
    inside functions counted (issue 31): the contracts of pyproject.toml's
    ``[tool.importlinter]``, checked by import-linter on the source tree."""
    proc = lint_imports(ROOT)
    report = proc.stdout[proc.stdout.find("Contracts") :]
    assert "Analyzed" in report, proc.stdout + proc.stderr
    assert proc.returncode == 0, report + proc.stderr


def test_the_test_command_checks_the_import_contracts():
    """The README's test command (which CI runs, tests/test_readme.py) runs lint-imports after
    the type check, without its cache."""
    readme = (ROOT / "README.md").read_text()
    command = next(line for line in readme.splitlines() if line.startswith("python3 -m venv")
                   and "pytest" in line)
    assert "&& .venv/bin/mypy && .venv/bin/lint-imports --no-cache && " in command


def test_the_layers_contract_is_the_layout():
    """pyproject.toml's layers are LAYERS, top first; TYPE_CHECKING imports are not excluded;
    every sub-package of pm_dhj is a layer."""
    pytest.importorskip("tomllib")
    config = _importlinter_config()
    assert config["root_package"] == "pm_dhj"
    assert config["exclude_type_checking_imports"] is False
    layers = next(c for c in config["contracts"] if c["type"] == "layers")
    assert tuple(reversed(layers["layers"])) == LAYERS
    assert layers["containers"] == ["pm_dhj"] and layers["exhaustive"] is True
    packages = {p.parent.name for p in PACKAGE.glob("*/__init__.py")}
    assert packages == set(LAYERS)
    assert any(c["type"] == "acyclic_siblings" for c in config["contracts"])


def test_the_contracts_see_an_upward_type_checking_import(tmp_path):
    """The same contracts on a small package of our own: a lower layer that names a higher
    one under ``if TYPE_CHECKING:`` breaks the layers and the no-cycle contracts."""
    pytest.importorskip("tomllib")
    text = (ROOT / "pyproject.toml").read_text()
    section = text[text.index("\n[tool.importlinter]\n") :]
    section = section[: section.index("[tool.pytest")].replace('"pm_dhj', '"fakepkg')
    (tmp_path / "pyproject.toml").write_text(section)
    package = tmp_path / "fakepkg"
    for name in LAYERS:
        (package / name).mkdir(parents=True)
        (package / name / "__init__.py").write_text("")
    (package / "__init__.py").write_text("")
    for shim in _importlinter_config()["contracts"][0]["exhaustive_ignores"]:
        (package / f"{shim}.py").write_text("")
    (package / "build" / "closed_loop.py").write_text("import fakepkg.kinematics.state\n")
    state = package / "kinematics" / "state.py"
    state.write_text("")
    kept = lint_imports(tmp_path)
    assert "Analyzed" in kept.stdout and kept.returncode == 0, kept.stdout + kept.stderr
    state.write_text(
        "from typing import TYPE_CHECKING\n\nif TYPE_CHECKING:\n"
        "    from fakepkg.build.closed_loop import Model\n"
    )
    broken = lint_imports(tmp_path)
    assert broken.returncode != 0, broken.stdout
    assert "fakepkg.kinematics is not allowed to import fakepkg.build" in broken.stdout
    assert "fakepkg.kinematics.state -> fakepkg.build.closed_loop (l.4)" in broken.stdout
    assert "No cycles are allowed in fakepkg" in broken.stdout


def test_no_import_inside_a_function_but_heavy_optional_ones():
    inner = inner_imports()
    allowed = LAZY_OK + ("importlib.metadata", "pm_dhj.formats.xacro_eval", ".xacro_eval")
    assert [i for i in inner if not any(lazy in i[2] for lazy in allowed)] == []


TOP_LEVEL_OK = {
    "pm_dhj/reports": ("matplotlib",),
    "pm_dhj/viz": ("matplotlib", "meshcat"),
    "pm_dhj/formats/xacro_eval.py": ("xacro",),  # itself imported only with a .xacro model
}
"""Packages whose modules are the users of a heavy module and may import it at the top."""


def test_heavy_modules_are_imported_only_where_declared():
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        allowed = next((v for k, v in TOP_LEVEL_OK.items() if rel.startswith(k)), ())
        for node in ast.parse(path.read_text()).body:  # module level only
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and not node.level:
                names = [node.module or ""]
            for name in names:
                heavy = [h for h in HEAVY if name == h or name.startswith(h + ".")]
                if heavy and not any(name.startswith(a) for a in allowed):
                    found.append(f"{rel}:{node.lineno}: {name}")
    assert found == []


def test_the_stages_import_nothing_heavy():
    code = (
        "import sys, pm_dhj.model, pm_dhj.kinematics, pm_dhj.dhj, pm_dhj.study, pm_dhj.io, "
        "pm_dhj.core.conventions, pm_dhj.core.rotations, pm_dhj.core.spatial; "
        f"print(sorted(h for h in {sorted(HEAVY)!r} if h in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_no_pyplot_and_no_backend_switch():
    """Reports build :class:`matplotlib.figure.Figure` s: writing one leaves the caller's
    backend and pyplot alone (a notebook keeps its inline backend)."""
    for path in sorted(PACKAGE.rglob("*.py")):
        tree = ast.parse(path.read_text())
        imported = [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
        imported += [n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
        assert not [m for m in imported if m.startswith("matplotlib.pyplot")], path
        calls = [ast.unparse(n.func) for n in ast.walk(tree) if isinstance(n, ast.Call)]
        assert "matplotlib.use" not in calls, path
    code = (
        "import sys, matplotlib; matplotlib.use('svg'); import pm_dhj; "
        "from pm_dhj.reports.sweep_report import write_outputs; "
        "r = pm_dhj.sweep(engine='analytic', grid={'y': [-0.01, 0.0, 0.01], 'z': [0.15], "
        "'rx': [-0.1, 0.0, 0.1], 'ry': [0.0]}, progress=False); "
        "write_outputs(r, sys.argv[1]); "
        "print(matplotlib.get_backend(), 'matplotlib.pyplot' in sys.modules)"
    )
    import tempfile

    with tempfile.TemporaryDirectory() as out:
        proc = subprocess.run(
            [sys.executable, "-c", code, out], capture_output=True, text=True, timeout=300
        )
        assert proc.returncode == 0, proc.stderr
        assert proc.stdout.split() == ["svg", "False"]
        assert (Path(out) / "cond_Jdh.png").stat().st_size > 1000


def test_importing_pm_dhj_loads_no_cli_module():
    code = "import sys, pm_dhj; print(sorted(m for m in sys.modules if m.startswith('pm_dhj.cli')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_stages_are_sub_packages_with_a_public_face():
    for stage in STAGES:
        init = PACKAGE / stage / "__init__.py"
        assert init.exists(), stage
        if stage != "cli":
            assert "__all__" in init.read_text(), stage


@pytest.mark.parametrize("name", sorted(modules()))
def test_every_module_opens_with_a_one_line_docstring(name):
    doc = ast.get_docstring(ast.parse(modules()[name].read_text()), clean=False)
    assert doc, f"{name} has no docstring"
    first = doc.splitlines()[0]
    assert first.strip() and len(first) <= 100 and first.rstrip()[-1] in ".:)", first


def _public_functions(tree):
    """Module-level functions and methods of classes whose name is public (and ``__init__``)."""
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            yield node
        elif isinstance(node, ast.ClassDef):
            for item in node.body:
                if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    yield item


def test_every_public_function_is_annotated_and_the_package_says_so():
    assert (PACKAGE / "py.typed").exists()
    missing = []
    for name, path in modules().items():
        for fn in _public_functions(ast.parse(path.read_text())):
            if fn.name.startswith("_") and fn.name != "__init__":
                continue
            params = [a for a in fn.args.args + fn.args.kwonlyargs if a.arg not in ("self", "cls")]
            if fn.returns is None or any(a.annotation is None for a in params):
                missing.append(f"{name}.{fn.name}")
    assert missing == []
