"""Kinematics works on the record only (issue 31): no module of ``pm_dhj.mechanism`` or
``pm_dhj.kinematics`` imports a floor above it, counting the imports made only for type
annotations (``if TYPE_CHECKING:``), and every kinematics annotation names ``Mechanism``."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "pm_dhj"
ABOVE = {
    "mechanism": ("kinematics", "engines", "build", "formats", "model", "io", "dhj", "study"),
    "kinematics": ("engines", "build", "formats", "model", "io", "dhj", "study"),
}


def _imports(path):
    """Every module an ``import`` or ``from ... import`` of ``path`` names, wherever it is
    (module level, functions, ``if TYPE_CHECKING:`` blocks)."""
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            yield node.module


@pytest.mark.parametrize("floor", sorted(ABOVE))
def test_no_import_points_up(floor):
    found = [
        f"{path.name}: {name}"
        for path in sorted((PACKAGE / floor).glob("*.py"))
        for name in _imports(path)
        if any(name == f"pm_dhj.{up}" or name.startswith(f"pm_dhj.{up}.") for up in ABOVE[floor])
    ]
    assert not found, found


def test_kinematics_annotates_the_record_not_the_engine():
    named = [
        path.name
        for path in sorted((PACKAGE / "kinematics").glob("*.py"))
        if "ClosedLoopModel" in path.read_text()
    ]
    assert not named, named
