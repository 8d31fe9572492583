"""Output stage, design report: ``designs.csv``, ``design_summary.json`` and ``designs.png``."""

from __future__ import annotations

from typing import TYPE_CHECKING

from pm_dhj.io.atomic import atomic_folder
from pm_dhj.io.jsonable import dumps
from pm_dhj.io.tables import write_design_csv
from pm_dhj.reports.figures import subplots
from pm_dhj.study.designs import summarize

if TYPE_CHECKING:  # annotations only
    from pathlib import Path

    from pm_dhj.core.annotations import PathLike
    from pm_dhj.study.designs import DesignStudy, DesignSummary


FILES = ["designs.csv", "designs.png", "design_summary.json"]


def write_outputs(study: DesignStudy, out: PathLike, min_reach: float = 1.0) -> DesignSummary:
    """Write the design study's files into ``out`` atomically. Returns the summary."""
    with atomic_folder(out, prefix=".designs-") as tmp:
        write_design_csv(study, tmp / "designs.csv")
        plot_designs(study, tmp / "designs.png")
        summary = summarize(study, min_reach)
        summary["files"] = list(FILES)
        (tmp / "design_summary.json").write_text(dumps(summary))
    return summary


def plot_designs(study: DesignStudy, path: Path) -> None:
    """GCI of J_dh against GCI of G, one panel per unit, best designs by each circled."""
    fig, axes = subplots(
        1,
        len(study.units),
        figsize=(5.2 * len(study.units), 4.4),
        dpi=100,
        squeeze=False,
    )
    for ax, unit in zip(axes[0], study.units):
        m = study.metrics[unit]
        ax.scatter(m["gci_G"], m["gci_Jdh"], s=12)
        for index, color, label in (
            ("gci_Jdh", "red", "best by GCI(J_dh)"),
            ("gci_G", "orange", "best by GCI(G)"),
        ):
            k = study.best(unit, index)
            if k is not None:
                ax.scatter(
                    [m["gci_G"][k]],
                    [m["gci_Jdh"][k]],
                    s=90,
                    facecolors="none",
                    edgecolors=color,
                    label=label,
                )
        ax.set_xlabel(f"GCI of G, lengths in {unit}")
        ax.set_ylabel("GCI of J_dh (unit-free)")
        ax.set_title(f"{len(study.designs)} designs of {study.mechanism} ({unit})")
        if ax.get_legend_handles_labels()[0]:  # no design reaches the workspace: no legend
            ax.legend(fontsize=8)
    fig.savefig(path)
