"""Output stage, joint-sweep report: the files of a serial arm's joint sweep.

``sweep.csv``, ``summary.json``, ``cond_maps.png`` and ``report.md``, written atomically.
"""

from __future__ import annotations

import csv
from typing import TYPE_CHECKING, Optional, TypedDict

import numpy as np
from matplotlib.colors import LogNorm
from numpy.typing import NDArray

from pm_dhj.dhj.indices import global_conditioning_index
from pm_dhj.io.atomic import atomic_folder
from pm_dhj.io.jsonable import dumps
from pm_dhj.reports.figures import subplots
from pm_dhj.reports.stats import Stats, finite_stats
from pm_dhj.reports.sweep_report import fmt

if TYPE_CHECKING:  # annotations only
    from pm_dhj.core.annotations import PathLike
    from pm_dhj.study.joint_sweep import JointSweepResult


CSV_NAME, SUMMARY_NAME, PLOT_NAME, REPORT_NAME = (
    "sweep.csv",
    "summary.json",
    "cond_maps.png",
    "report.md",
)


class UnitSummary(TypedDict):
    """Per unit of :func:`summarize`: counts, ``cond`` statistics (``min``/``median``/``max``,
    None where no configuration is regular) and the GCI."""

    n_configurations: int
    n_finished: int
    n_skipped: int
    n_ok: int
    cond_Jdh: Stats
    cond_J: Stats
    gci: float


class _Invariance(TypedDict):
    cond_Jdh_max_rel_diff_mm_vs_m: Optional[float]
    cond_J_ratio_mm_over_m: Optional[dict[str, float]]


class Invariance(_Invariance, total=False):
    """m against mm (``same_status_m_and_mm`` where some configuration is ok in both)."""

    same_status_m_and_mm: bool


class _JointSweepSummary(TypedDict):
    interrupted: str
    model: str
    frame: str
    selection: str
    joints: list[str]
    base_q: NDArray[np.float64]
    axes: dict[str, NDArray[np.float64]]
    per_unit: dict[str, UnitSummary]


class JointSweepSummary(_JointSweepSummary, total=False):
    """What :func:`summarize` returns (``summary.json``); ``files`` once written."""

    unit_invariance: Invariance
    files: list[str]


def summarize(result: JointSweepResult) -> JointSweepSummary:
    """Per unit counts, ``cond(J_dh)`` / ``cond(J)`` statistics and GCI; the unit invariance.
    ``n_finished`` counts the configurations computed (the rest ``n_skipped``, after an
    interruption: ``interrupted`` names the signal); the GCI is over the finished ones."""
    per_unit: dict[str, UnitSummary] = {}
    for unit, d in result.data.items():
        ok = d["status"] == "ok"
        computed = d["status"] != "skipped"
        with np.errstate(divide="ignore"):
            lci = np.where(ok, 1.0 / d["cond_Jdh"], 0.0)
        per_unit[unit] = {
            "n_configurations": int(d["status"].size),
            "n_finished": int(computed.sum()),
            "n_skipped": int(d["status"].size - computed.sum()),
            "n_ok": int(ok.sum()),
            "cond_Jdh": finite_stats(d["cond_Jdh"][ok]),
            "cond_J": finite_stats(d["cond_J"][ok]),
            "gci": float(global_conditioning_index(lci.ravel(), computed.ravel())),
        }
    summary: JointSweepSummary = {
        "interrupted": result.interrupted,
        "model": result.source,
        "frame": result.frame,
        "selection": result.selection,
        "joints": list(result.joint_names),
        "base_q": result.base,
        "axes": {name: values for name, values in result.axes},
        "per_unit": per_unit,
    }
    if {"m", "mm"} <= set(result.data):
        summary["unit_invariance"] = _invariance(result.data["m"], result.data["mm"])
    return summary


def _invariance(m, mm) -> Invariance:
    ok = (m["status"] == "ok") & (mm["status"] == "ok")
    both = (m["status"] != "skipped") & (mm["status"] != "skipped")
    if not ok.any():
        return {"cond_Jdh_max_rel_diff_mm_vs_m": None, "cond_J_ratio_mm_over_m": None}
    rel = np.abs(mm["cond_Jdh"][ok] - m["cond_Jdh"][ok]) / m["cond_Jdh"][ok]
    ratio = mm["cond_J"][ok] / m["cond_J"][ok]
    return {
        "cond_Jdh_max_rel_diff_mm_vs_m": float(rel.max()),
        "cond_J_ratio_mm_over_m": {"min": float(ratio.min()), "max": float(ratio.max())},
        # over the configurations computed in both units (an interrupted run: not all)
        "same_status_m_and_mm": bool(np.all((m["status"] == mm["status"])[both])),
    }


def write_csv(result: JointSweepResult, path: PathLike) -> list[str]:
    """Write the joint sweep's CSV to ``path``; returns the names of its axes."""
    names = [n for n, _ in result.axes]
    q = result.configurations()
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(
            ["unit", *result.joint_names, "status", "cond_Jdh", "cond_J", "lci", "problem"]
        )
        for unit, d in result.data.items():
            for idx in np.ndindex(result.shape):
                writer.writerow(
                    [unit, *(repr(float(v)) for v in q[idx])]
                    + [d["status"][idx], repr(float(d["cond_Jdh"][idx]))]
                    + [repr(float(d["cond_J"][idx])), repr(float(d["lci"][idx])), d["problem"][idx]]
                )
    return names


def _first_slice(values, n_axes):
    """The values over the first two axes (the others at their first value)."""
    return values[(slice(None),) * min(n_axes, 2) + (0,) * max(n_axes - 2, 0)]


def plot(result: JointSweepResult, path: PathLike) -> None:
    """cond(J_dh) (first unit) and cond(J) per unit: heat maps over the first two swept joints,
    or curves over the one swept joint (log scale)."""
    series = [("cond_Jdh", result.units[0], "cond(J_dh) (unit-free)")]
    series += [("cond_J", u, f"cond(J), lengths in {u}") for u in result.units]
    (n1, v1), *rest = result.axes
    if not rest:
        fig, ax = subplots(figsize=(7, 4.5), dpi=100)
        for key, unit, label in series:
            d = result.data[unit]
            ax.semilogy(v1, np.where(d["status"] == "ok", d[key], np.nan), label=label)
        ax.set_xlabel(f"{n1} (SI)")
        ax.set_ylabel("condition number")
        ax.legend()
        ax.set_title(f"{result.source}, frame {result.frame}")
    else:
        n2, v2 = rest[0]
        fig, axes = subplots(
            1, len(series), figsize=(5 * len(series), 4.4), dpi=100, layout="constrained"
        )
        for ax, (key, unit, label) in zip(axes, series):
            d = result.data[unit]
            ok = _first_slice(d["status"], len(result.axes)) == "ok"
            values = np.ma.masked_where(~ok, _first_slice(d[key], len(result.axes)))
            finite = values.compressed()
            finite = finite[np.isfinite(finite)]
            norm = (
                LogNorm(finite.min(), max(finite.max(), finite.min() * 1.0001))
                if finite.size
                else None
            )
            mesh = ax.pcolormesh(v2, v1, values, norm=norm, cmap="viridis", shading="nearest")
            fig.colorbar(mesh, ax=ax)
            ax.set_xlabel(f"{n2} (SI)")
            ax.set_ylabel(f"{n1} (SI)")
            ax.set_title(label, fontsize=10)
        fig.suptitle(f"{result.source}, frame {result.frame} (white: singular or invalid)")
    fig.savefig(path)


def report_markdown(summary: JointSweepSummary) -> str:
    lines = [f"# Joint sweep of {summary['model']} (frame {summary['frame']})", ""]
    lines.append(f"Selection `{summary['selection']}`; swept: {', '.join(summary['axes'])}.")
    lines.append("")
    if summary.get("interrupted"):
        lines += [
            f"Interrupted ({summary['interrupted']}): the configurations not computed are "
            "`skipped` in the CSV and left out of the statistics.",
            "",
        ]
    lines.append("| unit | ok / all | median cond(J_dh) | GCI | median cond(J) |")
    lines.append("|---|---|---|---|---|")
    for unit, pu in summary["per_unit"].items():
        lines.append(
            f"| {unit} | {pu['n_ok']} / {pu['n_configurations']} | {fmt(pu['cond_Jdh']['median'])} "
            f"| {fmt(pu['gci'])} | {fmt(pu['cond_J']['median'])} |"
        )
    ui = summary.get("unit_invariance")
    if ui and ui["cond_J_ratio_mm_over_m"]:
        lines += [
            "",
            f"cond(J_dh) differs by at most {fmt(ui['cond_Jdh_max_rel_diff_mm_vs_m'], 3)} "
            "(relative) between m and mm; cond(J) changes by a factor "
            f"{fmt(ui['cond_J_ratio_mm_over_m']['min'])}..{fmt(ui['cond_J_ratio_mm_over_m']['max'])}.",
        ]
    lines += ["", f"![condition numbers]({PLOT_NAME})", ""]
    return "\n".join(lines)


def write_joint_outputs(result: JointSweepResult, out: PathLike) -> JointSweepSummary:
    """Write the files into ``out`` atomically; returns the summary (with ``files``)."""
    with atomic_folder(out, prefix=".sweep-") as tmp:
        write_csv(result, tmp / CSV_NAME)
        plot(result, tmp / PLOT_NAME)
        summary = summarize(result)
        summary["files"] = [CSV_NAME, PLOT_NAME, SUMMARY_NAME, REPORT_NAME]
        (tmp / SUMMARY_NAME).write_text(dumps(summary))
        (tmp / REPORT_NAME).write_text(report_markdown(summary))
    return summary


__all__ = ["summarize", "write_joint_outputs"]
