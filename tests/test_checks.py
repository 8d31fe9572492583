"""Issue 31's size and type checks: files of at most 600 lines, at most 8 top-level modules,
absolute imports, and ``Any`` in public signatures only where a caller truly passes several
kinds (<= 40)."""

import ast
from pathlib import Path

from tests.helpers import ROOT

PACKAGE = ROOT / "pm_dhj"
MAX_LINES = 600
MAX_TOP_LEVEL_MODULES = 8
MAX_ANY = 40
ARRAY_TYPES = ("NDArray", "ndarray")
"""``NDArray[Any]`` names an array (of any dtype): its ``Any`` is the dtype, not counted."""


def _sources():
    return sorted(PACKAGE.rglob("*.py"))


def test_no_file_above_600_lines():
    counts = {
        p.relative_to(ROOT).as_posix(): len(p.read_text().splitlines()) for p in _sources()
    }
    assert len(counts) > 50
    offenders = {name: n for name, n in sorted(counts.items()) if n > MAX_LINES}
    assert offenders == {}, "files above %d lines:\n%s" % (
        MAX_LINES,
        "\n".join(f"  {n:5d} {name}" for name, n in offenders.items()),
    )


def test_at_most_8_top_level_modules():
    """``pm_dhj/`` holds its ``__init__`` and the old paths' one-line shims, no more."""
    modules = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert "__init__.py" in modules
    assert len(modules) <= MAX_TOP_LEVEL_MODULES, modules


def relative_imports(source):
    """Line numbers of the relative imports (``from . import x``, ``from .m import x``)."""
    return [
        node.lineno
        for node in ast.walk(ast.parse(source))
        if isinstance(node, ast.ImportFrom) and node.level
    ]


def test_every_import_in_pm_dhj_is_absolute():
    """``from pm_dhj.core.errors import InputError``, never ``from ..errors import ...``: the
    import-linter contracts and a reader see where a name comes from."""
    assert relative_imports("from . import a\nimport b\nfrom ..c import d\n") == [1, 3]
    found = [
        f"{p.relative_to(ROOT).as_posix()}:{line}"
        for p in _sources()
        for line in relative_imports(p.read_text())
    ]
    assert found == [], found


def count_any(annotation):
    """How many times ``typing.Any`` appears in an annotation (a string annotation is parsed),
    not counting the dtype of ``NDArray[...]``/``np.ndarray[...]``."""
    if annotation is None:
        return 0
    if isinstance(annotation, ast.Constant) and isinstance(annotation.value, str):
        try:
            annotation = ast.parse(annotation.value, mode="eval").body
        except SyntaxError:
            return 0
    if isinstance(annotation, ast.Subscript):
        if ast.unparse(annotation.value).split(".")[-1] in ARRAY_TYPES:
            return 0
    if isinstance(annotation, ast.Name) and annotation.id == "Any":
        return 1
    if isinstance(annotation, ast.Attribute) and annotation.attr == "Any":
        return 1
    return sum(count_any(child) for child in ast.iter_child_nodes(annotation))


def public_functions(tree):
    """Public module-level functions and public methods of public classes."""
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            candidates = [node]
        elif isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
            candidates = [
                item
                for item in node.body
                if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef))
            ]
        else:
            candidates = []
        yield from (fn for fn in candidates if not fn.name.startswith("_"))


def any_in_signatures(source):
    """``Any`` in the parameters (``*args``, ``**kwargs`` included) and returns of the public
    functions and methods of one module's source."""
    found = 0
    for fn in public_functions(ast.parse(source)):
        args = fn.args
        params = [*args.posonlyargs, *args.args, *args.kwonlyargs]
        params += [a for a in (args.vararg, args.kwarg) if a is not None]
        found += sum(count_any(a.annotation) for a in params) + count_any(fn.returns)
    return found


def _is_public_module(path: Path) -> bool:
    parts = path.relative_to(PACKAGE).with_suffix("").parts
    return not any(p.startswith("_") and p not in ("__init__", "__main__") for p in parts)


def test_the_any_counter_counts_every_form():
    source = '''
from typing import Any, Optional
import typing
def f(a: Any, b: Optional[Any], c: dict[str, Any], *args: Any, **kw: "Any") -> list[Any]: ...
def g(x: NDArray[Any], y: "np.ndarray[Any, Any]", z: int) -> typing.Any: ...
def _private(a: Any) -> Any: ...
class Public:
    def method(self, a: Any | None, *, b: tuple[Any, ...]) -> None: ...
    def _hidden(self, a: Any) -> Any: ...
    def __init__(self, a: Any) -> None: ...
class _Private:
    def method(self, a: Any) -> Any: ...
'''
    assert any_in_signatures(source) == 6 + 1 + 2


def test_any_in_public_signatures_at_most_40():
    per_file = {}
    for path in _sources():
        if _is_public_module(path):
            count = any_in_signatures(path.read_text())
            if count:
                per_file[path.relative_to(ROOT).as_posix()] = count
    total = sum(per_file.values())
    per_package = {}
    for name, count in per_file.items():
        package = name.split("/")[1] if name.count("/") > 1 else "(top)"
        per_package[package] = per_package.get(package, 0) + count
    table = "\n".join(f"  {n:4d} {name}" for name, n in sorted(per_file.items()))
    packages = ", ".join(f"{p} {n}" for p, n in sorted(per_package.items()))
    print(f"Any in public signatures: {total} ({packages})\n{table}")
    assert total <= MAX_ANY, f"{total} Any in public signatures ({packages}):\n{table}"
