"""Draw the layers of pm_dhj (docs/images/layers.png) from the import contract in pyproject.

The layers are read from ``pyproject.toml``'s ``[tool.importlinter]`` ``layers`` contract (the
one the test command checks), top first as import-linter lists them. The list drawn is
written into the PNG's metadata (``Layers``), so that ``tests/test_docs_layers.py`` can tell
a figure that was not redrawn after the contract changed.

Run from the repository's root: ``python docs/draw_layers.py`` (Matplotlib, no pyplot).
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10: no contract is read, the fallback order is drawn
    tomllib = None  # type: ignore[assignment]

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "images" / "layers.png"

OWNS = {
    "core": "errors, statuses, units, conventions, rotations, spatial algebra, validation",
    "mechanism": "the mechanism as data: the frozen Mechanism record, Task, loops, points",
    "kinematics": "algorithms on the record: closure, continuation, screws, limits, modes",
    "engines": "the Engine protocol, one evaluate(inputs); generic, closed forms, serial",
    "build": "Pinocchio model + loops + task -> Mechanism: surgery, home, mobility",
    "formats": "every reader and writer: pm: URDF, Gepetto, xacro, MJCF, SDF, task files",
    "model": "the bundled mechanisms: registry, design parameters, generator, describe",
    "io": "plain outputs: CSV tables, JSON, atomic folders",
    "dhj": "J_a, selection S, J_dh = S V_p J_a, indices: results, pipeline, api",
    "differentiation": "exact derivatives of J_dh and its indices through the loops",
    "study": "grids, sweeps, compare, designs, optimize (one Executor), Pareto",
    "reports": "the figures and words of studies: PNG maps, Markdown, summaries",
    "viz": "Meshcat views: colours, page, drawing, server",
    "cli": "pm-dhj: options, flags -> API parameters, one-line errors",
}
"""What each layer owns, in one line (docs/guide/overview.md says it at length)."""


def contract_layers(pyproject: Path = ROOT / "pyproject.toml") -> tuple[str, ...] | None:
    """The layers of pyproject's import-linter ``layers`` contract, bottom to top, as folder
    names (``pm_dhj.`` dropped; siblings written ``a | b`` or ``a : b`` kept as one layer),
    or None where pyproject has no such contract."""
    if tomllib is None:
        return None
    config = tomllib.loads(pyproject.read_text(encoding="utf-8"))
    contracts = config.get("tool", {}).get("importlinter", {}).get("contracts", [])
    for contract in contracts:
        if contract.get("type") == "layers":
            names = []
            for layer in contract["layers"]:
                parts = [p.strip() for p in re.split(r"[|:]", layer) if p.strip()]
                names.append(" | ".join(p.removeprefix("pm_dhj.") for p in parts))
            return tuple(reversed(names))
    return None


def layers() -> tuple[str, ...]:
    """The layers to draw, bottom to top: the contract's (a RuntimeError where pyproject has
    none, or on Python 3.10, which cannot read TOML)."""
    names = contract_layers()
    if names is None:
        raise RuntimeError(
            "pyproject.toml: no import-linter layers contract read (Python >= 3.11)"
        )
    return names


def draw(names: tuple[str, ...], out: Path = OUT) -> Path:
    """One box per layer, bottom to top, each with what it owns; arrows say "imports only
    below". The list is stored in the PNG's ``Layers`` text field."""
    import matplotlib  # the docs' tool: Matplotlib only when drawing
    from matplotlib.figure import Figure
    from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

    height = 0.42
    fig = Figure(figsize=(9.0, 0.46 * len(names) + 0.9), dpi=110)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.set_xlim(0, 10)
    ax.set_ylim(-0.95, len(names) + 0.3)
    ax.axis("off")
    cmap = matplotlib.colormaps["viridis"]
    for k, name in enumerate(names):
        colour = cmap(0.15 + 0.75 * k / max(1, len(names) - 1))
        ax.add_patch(
            FancyBboxPatch(
                (0.3, k - height / 2),
                8.6,
                height * 1.0,
                boxstyle="round,pad=0.04",
                facecolor=(*colour[:3], 0.28),
                edgecolor=colour,
            )
        )
        ax.text(0.5, k, name, va="center", ha="left", fontsize=11, fontweight="bold")
        owns = " / ".join(OWNS.get(part, "") for part in name.split(" | ")).strip(" /")
        ax.text(2.55, k, owns, va="center", ha="left", fontsize=8.5, color="#222")
        if k:
            ax.add_patch(
                FancyArrowPatch(
                    (9.35, k - 0.08),
                    (9.35, k - 0.92),
                    arrowstyle="-|>",
                    mutation_scale=10,
                    color="#555",
                )
            )
    ax.text(
        5.0,
        -0.85,
        "every import points down (or sideways inside its own package); "
        "TYPE_CHECKING imports count",
        ha="center",
        va="bottom",
        fontsize=8.5,
        style="italic",
        color="#333",
    )
    ax.text(9.35, len(names) - 0.55, "imports", ha="center", fontsize=8, color="#555")
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, metadata={"Layers": ",".join(names), "Software": None})
    return out


def main(argv: list[str] | None = None) -> int:
    """Draw the figure (``--out`` to write elsewhere); print where and which layers."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args(argv)
    names = layers()
    source = "pyproject's import-linter contract" if contract_layers() else "the fallback order"
    print(f"{draw(names, args.out)}: {len(names)} layers from {source}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
