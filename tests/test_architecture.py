"""The shape of the code: stages as sub-packages, no import cycle, the CLI only a client."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers import ROOT

PACKAGE = ROOT / "pm_dhj"
STAGES = (
    "core",
    "mechanism",
    "kinematics",
    "engines",
    "build",
    "formats",
    "model",
    "dhj",
    "differentiation",
    "study",
    "io",
    "reports",
    "viz",
    "cli",
)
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


def resolve(importer, node, known):
    """Modules of pm_dhj that an ``import`` / ``from ... import`` node names."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names if a.name.split(".")[0] == "pm_dhj"]
    package = (
        importer
        if (PACKAGE / "/".join(importer.split(".")[1:]) / "__init__.py").exists()
        else importer.rsplit(".", 1)[0]
    )
    base = package.split(".")
    if node.level:
        base = base[: len(base) - node.level + 1]
        target = ".".join(base + ([node.module] if node.module else []))
    else:
        target = node.module or ""
    if target.split(".")[0] != "pm_dhj":
        return []
    # ``from .pkg import sub`` names the sub-module where one exists
    found = [f"{target}.{a.name}" for a in node.names if f"{target}.{a.name}" in known]
    return found or [target]


def _type_checking_imports(tree):
    """Imports under ``if TYPE_CHECKING:``: names for annotations only, never executed, so no
    dependency between packages (as import-linter's ``exclude_type_checking_imports``)."""
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and ast.unparse(node.test) in (
            "TYPE_CHECKING",
            "typing.TYPE_CHECKING",
        ):
            found |= {n for n in ast.walk(node) if isinstance(n, (ast.Import, ast.ImportFrom))}
    return found


def import_graph():
    known = modules()
    graph, inner = {}, []
    for name, path in known.items():
        tree = ast.parse(path.read_text(), str(path))
        edges = set()
        typing_only = _type_checking_imports(tree)
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)) and node not in typing_only:
                edges.update(t for t in resolve(name, node, known) if t in known and t != name)
        for func in (
            n for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))
        ):
            for node in ast.walk(func):
                if isinstance(node, (ast.Import, ast.ImportFrom)):
                    inner.append((name, node.lineno, ast.unparse(node)))
        graph[name] = edges
    return graph, inner


def find_cycle(graph):
    state, stack = {}, []

    def visit(node):
        state[node] = "open"
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == "open":
                return stack[stack.index(nxt) :] + [nxt]
            if nxt not in state:
                cycle = visit(nxt)
                if cycle:
                    return cycle
        state[node] = "done"
        stack.pop()
        return None

    for node in sorted(graph):
        if node not in state:
            cycle = visit(node)
            if cycle:
                return cycle
    return None


def test_graph_builder_sees_a_cycle_when_there_is_one():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_no_import_cycle_in_pm_dhj():
    graph, _ = import_graph()
    assert len(graph) > 30 and "pm_dhj.dhj.api" in graph["pm_dhj.study.sweep"]
    assert find_cycle(graph) is None


def test_only_the_cli_imports_the_cli():
    graph, _ = import_graph()
    offenders = [
        (m, t)
        for m, targets in graph.items()
        for t in targets
        if t.startswith("pm_dhj.cli") and not m.startswith("pm_dhj.cli")
    ]
    assert offenders == []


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
"""Sub-packages from the bottom up: a package imports only packages below it (and the
top-level helper modules: errors, units, validate, spatial, processes)."""


def _package(module):
    parts = module.split(".")
    return parts[1] if len(parts) > 2 else None


def test_packages_form_acyclic_layers():
    """model -> kinematics is allowed only one way, io below study, reports above study: the
    graph of sub-packages (modules merged into their package) has no cycle."""
    graph, _ = import_graph()
    packages = {}
    for module, targets in graph.items():
        source = _package(module)
        if source is None:
            continue
        for target in targets:
            other = _package(target)
            if other is not None and other != source:
                packages.setdefault(source, set()).add(other)
    for name in list(packages):
        for target in packages[name]:
            packages.setdefault(target, set())
    assert find_cycle(packages) is None, find_cycle(packages)
    upward = [
        (a, b)
        for a, targets in packages.items()
        for b in targets
        if LAYERS.index(b) > LAYERS.index(a)
    ]
    assert upward == [], upward


def test_no_import_inside_a_function_but_heavy_optional_ones():
    _, inner = import_graph()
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
