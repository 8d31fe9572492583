"""The layers figure of docs/guide/overview.md, its table and pyproject's import contract agree.

``docs/draw_layers.py`` draws ``docs/images/layers.png`` from the ``layers`` contract of
import-linter in ``pyproject.toml`` and stores the list it drew in the PNG; the page's table
has one row per layer folder.
"""

import importlib.util
import re

import pytest

from tests.helpers import ROOT

pytest.importorskip("tomllib")  # Python >= 3.11 reads pyproject's contract (3.10: skipped)

DOCS = ROOT / "docs"
FIGURE = DOCS / "images" / "layers.png"
PAGE = DOCS / "guide" / "overview.md"


def _script():
    spec = importlib.util.spec_from_file_location("draw_layers", DOCS / "draw_layers.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _drawn():
    from PIL import Image  # Matplotlib's own dependency

    with Image.open(FIGURE) as image:
        return tuple(image.text["Layers"].split(","))


def test_the_contract_reader_takes_import_linters_layers_top_first(tmp_path):
    pyproject = tmp_path / "pyproject.toml"
    pyproject.write_text(
        '[tool.importlinter]\nroot_package = "pm_dhj"\n\n'
        '[[tool.importlinter.contracts]]\nname = "independent"\ntype = "independence"\n'
        'modules = ["pm_dhj.viz", "pm_dhj.reports"]\n\n'
        '[[tool.importlinter.contracts]]\nname = "layers"\ntype = "layers"\n'
        'layers = ["pm_dhj.cli", "pm_dhj.viz | pm_dhj.reports", "core"]\n'
    )
    assert _script().contract_layers(pyproject) == ("core", "viz | reports", "cli")
    pyproject.write_text('[tool.ruff]\nline-length = 100\n')
    assert _script().contract_layers(pyproject) is None


def test_the_figure_draws_pyprojects_contract():
    contract = _script().contract_layers()
    assert contract is not None, "pyproject.toml holds the import-linter layers contract"
    assert _drawn() == contract, "redraw it: python docs/draw_layers.py"


def test_the_figure_is_up_to_date_and_every_folder_is_a_layer():
    layers = _script().layers()
    assert _drawn() == layers, "redraw it: python docs/draw_layers.py"
    folders = {p.name for p in (ROOT / "pm_dhj").iterdir() if any(p.glob("*.py"))}
    drawn = {part for layer in layers for part in layer.split(" | ")}
    assert drawn == folders - {"models"}


def test_the_page_shows_the_figure_and_a_row_per_layer_in_order():
    text = PAGE.read_text(encoding="utf-8")
    assert "(../images/layers.png)" in text
    rows = re.findall(r"^\| `([a-z_]+)/` \|", text, flags=re.M)
    layers = [part for layer in _script().layers() for part in layer.split(" | ")]
    assert rows == layers
