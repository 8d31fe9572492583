"""Output stage, sweep report: ``summary.json``, PNG heat maps and ``report.md`` (plus the CSVs).

Everything is first written into a temporary folder inside ``out`` and then moved into place
(:func:`~pm_dhj.io.atomic.atomic_folder`), so a crash never leaves half a file; an interrupted
sweep still writes what it computed.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import TYPE_CHECKING, Optional, cast

import numpy as np
from matplotlib.colors import LogNorm, Normalize, to_rgba
from matplotlib.patches import Patch

from pm_dhj.dhj.indices import global_conditioning_index
from pm_dhj.io.atomic import atomic_folder
from pm_dhj.io.jsonable import dumps
from pm_dhj.io.tables import CSV_NAME, SELECTIONS_NAME, write_csv, write_selection_csv
from pm_dhj.reports.figures import subplots
from pm_dhj.reports.stats import finite_stats
from pm_dhj.reports.sweep_summary import (
    GridSummary,
    SelectionSummary,
    SweepSummary,
    Transmission,
    UnitInvariance,
    UnitSweep,
)

if TYPE_CHECKING:  # annotations only
    from pm_dhj.core.annotations import PathLike
    from pm_dhj.study.sweep import SweepResult


SUMMARY_NAME, REPORT_NAME = "summary.json", "report.md"
STATUS_COLORS = {
    "singular": ("#ff00ff", "singular"),
    "singular-inverse": ("#e377c2", "singular: inverse (type I)"),
    "singular-direct": ("#9467bd", "singular: direct (type II)"),
    "unreachable": ("#c8c8c8", "unreachable"),
    "limit": ("#17becf", "outside joint limits"),
    "invalid-selection": ("#ffa500", "selection invalid"),
    "constraint-singular": ("#8c564b", "constraint-singular (a constraint singularity)"),
    "error": ("#d62728", "error"),
    "skipped": ("#9fd8ff", "skipped (not computed)"),
}
"""Map colour and legend text of every status but ``ok`` (which takes the colour scale)."""


def _classed(status, singularity):
    """Statuses with ``singular`` split by singularity class (each class its own colour)."""
    out = status.astype(object).copy()
    for kind in ("inverse", "direct"):
        out[(status == "singular") & (singularity == kind)] = f"singular-{kind}"
    return out


def summarize(result: SweepResult) -> SweepSummary:
    """The numbers ``summary.json`` and ``report.md`` state. ``n_poses`` counts the grid,
    ``n_finished`` the poses computed (the rest ``n_skipped``, after an interruption); the
    shares are of the finished poses."""
    per_unit: dict[str, UnitSweep] = {}
    for unit in result.units:
        d, status = result.data[unit], result.data[unit]["status"]
        ok = status == "ok"
        computed = status != "skipped"
        n = max(int(computed.sum()), 1)
        per_unit[unit] = {
            "n_poses": int(status.size),
            "n_finished": int(computed.sum()),
            "n_skipped": int(status.size - computed.sum()),
            "n_ok": int(ok.sum()),
            "share_singular": float((status == "singular").sum() / n),
            "share_unreachable": float((status == "unreachable").sum() / n),
            "share_limit": float((status == "limit").sum() / n),
            "share_invalid_selection": float((status == "invalid-selection").sum() / n),
            "cond_G": finite_stats(d["cond_G"][ok]),
            "cond_Jdh": finite_stats(d["cond_Jdh"][ok]),
            "cond_fro_Jdh": finite_stats(d["cond_fro_Jdh"][ok]),
            "lci": finite_stats(d["lci"][ok]),
            # over the feasible workspace: poses that close within the joint limits
            "gci": global_conditioning_index(
                d["lci"], computed & (status != "unreachable") & (status != "limit")
            ),
            **_transmission_summary(d, computed, status, n),
        }
    out: SweepSummary = {
        "model": result.model,
        "engine": result.engine,
        "motion": result.motion,
        "selection": result.selection,
        "units": list(result.units),
        "interrupted": result.interrupted,
        "grid": _grid_summary(result.grid),
        "per_unit": per_unit,
        # kept for the paper's grid (its layers are z); None where the layers are not z
        "z_invariance_max_rel_diff_cond_Jdh": (
            _z_invariance(result) if result.grid.coords[1] == "z" else None
        ),
        "layers": {
            "coordinate": result.grid.coords[1],
            "max_rel_diff_cond_Jdh": _z_invariance(result),
        },
    }
    if {"m", "mm"} <= set(result.units):
        out["unit_invariance"] = _unit_invariance(result)
    if result.selection_study is not None:
        out["selection_study"] = _selection_summary(result)
    return out


def _transmission_summary(d, computed, status, n) -> Transmission:
    """``gti`` (mean LTI over the reachable workspace: closed poses within the limits),
    LTI statistics of the ok poses and the share of each singularity class."""
    reachable = computed & (status != "unreachable") & (status != "limit")
    classes = d["singularity"]
    # a constraint singularity's LTI is undefined (null), and it transmits nothing: 0 in GTI
    lti = np.where(classes == "constraint", 0.0, d["lti"])[reachable]
    lti = lti[np.isfinite(lti)]
    return {
        "gti": float(lti.mean()) if lti.size else None,
        "lti": finite_stats(d["lti"][status == "ok"]),
        "share_singularity": {
            kind: float((classes[computed] == kind).sum() / n)
            # "unknown": no actuation geometry, or a row that failed; the shares sum to 1
            for kind in ("none", "inverse", "direct", "constraint", "unknown")
        },
    }


def _is_angle(coord):
    return coord.startswith("r")


def _grid_summary(grid) -> GridSummary:
    """Per axis ``<coord>_m`` or ``<coord>_deg``: min, max, count (the paper's grid: ``y_m``,
    ``z_m``, ``rx_deg``, ``ry_deg``), the axes' coordinates and the pose count."""
    out: GridSummary = {}
    for k, coord in enumerate(grid.coords):
        values = grid.axis(k) * (180 / np.pi if _is_angle(coord) else 1.0)
        key = f"{coord}_{'deg' if _is_angle(coord) else 'm'}"
        out[key] = {"min": float(values.min()), "max": float(values.max()), "count": len(values)}
    return {**out, "coords": list(grid.coords), "n_poses": grid.size}


def _grid_coords(grid: GridSummary) -> list[str]:
    """The ``coords`` of a grid summary (the list :func:`_grid_summary` writes)."""
    return cast("list[str]", grid["coords"])


def _axis_text(coord, axis):
    """``rx -50..50 deg (101)`` or ``z 100..200 mm (3)`` from a summary axis."""
    if _is_angle(coord):
        return f"{coord} {axis['min']:g}..{axis['max']:g} deg ({axis['count']})"
    return f"{coord} {axis['min'] * 1000:g}..{axis['max'] * 1000:g} mm ({axis['count']})"


def _unit_invariance(result) -> UnitInvariance:
    m, mm = result.data["m"], result.data["mm"]
    both = (m["status"] == "ok") & (mm["status"] == "ok")
    rel = np.abs(mm["cond_Jdh"][both] - m["cond_Jdh"][both]) / m["cond_Jdh"][both]
    ratio = mm["cond_G"][both] / m["cond_G"][both]
    return {
        "cond_Jdh_max_rel_diff_mm_vs_m": float(rel.max()) if rel.size else None,
        "cond_G_ratio_mm_over_m": finite_stats(ratio),
        "status_identical": bool(np.array_equal(m["status"], mm["status"])),
    }


LAYER_INVARIANCE = 1e-6
"""Below this relative difference of cond(J_dh) across the grid's layers, the report says that
the layer coordinate changes no Jacobian (the 2PUS-2PRS's z: round-off, 1e-12)."""


def _z_invariance(result):
    """Largest relative difference of cond(J_dh) across the layers (second axis) of the grid,
    whatever coordinate they drive (z in the paper's grid); None with one layer."""
    d = result.data[result.units[0]]
    cond = np.where(d["status"] == "ok", d["cond_Jdh"], np.nan)
    if cond.shape[1] < 2:
        return None
    ref = cond[:, :1]
    with np.errstate(invalid="ignore"):
        rel = np.abs(cond - ref) / ref
    return float(np.nanmax(rel)) if np.isfinite(rel).any() else None


def _selection_summary(result) -> SelectionSummary:
    unit = result.units[0]
    study = result.selection_study
    gcis = np.array([s[unit]["gci"] for s in study])
    medians = np.array([s[unit]["median"] for s in study])
    diffs = [s.get("max_rel_diff_units") for s in study if s.get("max_rel_diff_units") is not None]
    return {
        "n_valid_selections": len(study),
        "unit": unit,
        "gci": finite_stats(gcis),
        "median_cond_Jdh": finite_stats(medians),
        "best": study[0]["selection"] if study else None,
        "worst": study[-1]["selection"] if study else None,
        "same_result_claim_holds": bool(
            len(study) < 2 or np.ptp(gcis) <= 1e-6 * np.abs(gcis).max()
        ),
        "each_unit_invariant_max_rel_diff": max(diffs) if diffs else None,
        "note": study[0].get("note", "") if study else "",
    }


def _middle(values):
    return values[len(values) // 2]


def _slice(result, unit, name):
    """The map of the last two axes (rx, ry) at the middle layer (z) and the first outer value."""
    iz = len(result.grid.axis(1)) // 2
    return result.data[unit][name][0, iz], result.data[unit]["status"][0, iz]


def _value_text(coord, value):
    return (
        f"{coord} = {np.degrees(value):g} deg"
        if _is_angle(coord)
        else (f"{coord} = {value * 1000:g} mm")
    )


def _slice_label(result):
    g = result.grid
    return ", ".join(
        [_value_text(g.coords[0], g.axis(0)[0]), _value_text(g.coords[1], _middle(g.axis(1)))]
    )


def _map_axis(grid, k):
    """Values and label of map axis ``k`` (2: rows, 3: columns) in deg or mm."""
    coord = grid.coords[k]
    if _is_angle(coord):
        names = {"rx": "rx = theta", "ry": "ry = psi"}
        return np.degrees(grid.axis(k)), f"{names.get(coord, coord)} (deg)"
    return grid.axis(k) * 1000, f"{coord} (mm)"


def _heat_map(ax, result, unit, name, norm, label):
    """One (rx, ry) map: ok poses on the colour scale, the others in their status colour.
    Returns the image (for the colour bar) and the statuses shown."""
    values, status = _slice(result, unit, name)
    status = _classed(status, _slice(result, unit, "singularity")[0])
    (rx, rx_label), (ry, ry_label) = _map_axis(result.grid, 2), _map_axis(result.grid, 3)
    shown = np.ma.masked_where(status != "ok", values)
    layer = np.zeros(values.shape + (4,))  # every other status in its colour, ok transparent
    for state, (color, _) in STATUS_COLORS.items():
        layer[status == state] = to_rgba(color)
    extent = _extent(ry, rx)
    if extent is not None:  # an even grid: two images (one draw call each, rasterised)
        common = {"extent": extent, "origin": "lower", "aspect": "auto"}
        common["interpolation"] = "nearest"
        mesh = ax.imshow(shown, norm=norm, cmap="viridis", **common)
        ax.imshow(layer, **common)
    else:  # uneven axes: cells centred on the values, as before
        mesh = ax.pcolormesh(
            ry, rx, shown, norm=norm, cmap="viridis", shading="nearest", rasterized=True
        )
        ax.pcolormesh(ry, rx, layer, shading="nearest", rasterized=True)
    ax.set_xlabel(ry_label)
    ax.set_ylabel(rx_label)
    ax.set_title(label, fontsize=10)
    return mesh, set(np.unique(status.astype(str)))


def _extent(x, y):
    """``imshow``'s extent of cells centred on the increasing, evenly spaced ``x`` and ``y``
    (what ``pcolormesh(shading="nearest")`` draws), None where they are not."""
    out = []
    for values in (x, y):
        step = np.diff(values)
        if len(values) < 2 or not (step > 0).all() or np.ptp(step) > 1e-9 * step.mean():
            return None
        out += [values[0] - step[0] / 2, values[-1] + step[-1] / 2]
    return out


def _margins(fig, right=0.97, **spacing):
    """Fixed margins (room for the labels, the colour bar and the status key below): the
    maps' figures skip the constrained layout, which took most of their drawing time."""
    fig.subplots_adjust(left=0.1, right=right, bottom=0.17, top=0.93, **spacing)


def _legend(fig, shown):
    """The key of the status colours, for the statuses that appear (none: no legend)."""
    handles = [
        Patch(color=color, label=label)
        for state, (color, label) in STATUS_COLORS.items()
        if state in shown
    ]
    if handles:
        fig.legend(
            handles=handles,
            loc="lower center",
            ncol=len(handles),
            frameon=False,
            fontsize=8,
        )


def _norm(result, names_units):
    values = np.concatenate(
        [_slice(result, u, n)[0][_slice(result, u, n)[1] == "ok"] for n, u in names_units]
    )
    values = values[np.isfinite(values) & (values > 0)]
    if not values.size:
        return LogNorm(1, 10)
    return LogNorm(values.min(), max(values.max(), values.min() * 1.0001))


def plot_maps(result: SweepResult, folder: Path) -> list[str]:
    """PNG heat maps: cond(G) per unit on one shared colour scale (so the unit's effect shows),
    cond(J_dh) of all units side by side. Returns the file names."""
    files, where = [], _slice_label(result)
    shared = _norm(result, [("cond_G", u) for u in result.units])
    others = ", ".join(f"cond_G_{u}.png" for u in result.units)
    for unit in result.units:
        fig, ax = subplots(figsize=(6.4, 5.2), dpi=100, layout=None)
        _margins(fig, right=0.93)
        mesh, shown = _heat_map(
            ax, result, unit, "cond_G", shared, f"cond(G), lengths in {unit}  ({where})"
        )
        fig.colorbar(mesh, ax=ax, label=f"cond(G) (log scale, one scale for {others})")
        _legend(fig, shown)
        name = f"cond_G_{unit}.png"
        fig.savefig(Path(folder) / name)
        files.append(name)
    norm = _norm(result, [("cond_Jdh", u) for u in result.units])
    files.append(
        _side_by_side(
            result,
            folder,
            "cond_Jdh",
            norm,
            "cond(J_dh)",
            "cond(J_dh) (unit-free, log scale)",
            where,
        )
    )
    if np.isfinite(np.asarray(result.data[result.units[0]]["lti"], float)).any():
        files.append(_plot_lti(result, folder, where))
    if result.selection_study:
        files.append(_plot_selections(result, folder))
    return files


def _side_by_side(result, folder, name, norm, title, label, where):
    """``<name>.png``: the map of ``name`` in every unit side by side on one colour scale,
    the other statuses (singular classes apart) in their colours."""
    fig, axes = subplots(
        1,
        len(result.units),
        figsize=(5.6 * len(result.units), 5.2),
        dpi=100,
        squeeze=False,
        layout=None,
    )
    _margins(fig, wspace=0.3)
    fig.subplots_adjust(left=0.06)
    shown = set()
    for ax, unit in zip(axes[0], result.units):
        mesh, seen = _heat_map(
            ax, result, unit, name, norm, f"{title}, lengths in {unit}  ({where})"
        )
        shown |= seen
    fig.colorbar(mesh, ax=list(axes[0]), label=label)
    _legend(fig, shown)
    fig.savefig(Path(folder) / f"{name}.png")
    return f"{name}.png"


def _plot_lti(result, folder, where):
    """``lti.png``: the local transmission index (0..1, linear) of every unit side by side."""
    return _side_by_side(
        result,
        folder,
        "lti",
        Normalize(0.0, 1.0),
        "LTI",
        "local transmission index (unit-free)",
        where,
    )


def _plot_selections(result, folder):
    unit = result.units[0]
    study = result.selection_study
    fig, ax = subplots(figsize=(7.5, 4.5), dpi=100)
    med = [s[unit]["median"] for s in study]
    gci = [s[unit]["gci"] for s in study]
    ax.scatter(med, gci, s=10)
    texts = [s["selection"] for s in study]
    k = texts.index(result.selection) if result.selection in texts else None
    if k is not None:
        ax.scatter(
            [med[k]],
            [gci[k]],
            s=60,
            facecolors="none",
            edgecolors="red",
            label=f"default: {result.selection}",
        )
        ax.legend(fontsize=8)
    ax.set_xscale("log")
    ax.set_xlabel("median cond(J_dh) over the workspace")
    ax.set_ylabel("GCI (mean LCI)")
    ax.set_title(f"{len(study)} valid extended selections: GCI vs median cond(J_dh)")
    fig.savefig(Path(folder) / "selections.png")
    return "selections.png"


def fmt(v: Optional[float], digits: int = 4) -> str:
    """A number for people: ``n/a`` for missing or non-finite values."""
    return (
        "n/a" if v is None or (isinstance(v, float) and not np.isfinite(v)) else f"{v:.{digits}g}"
    )


def _maps_caption(summary):
    """What the maps show, by the grid's own coordinates: ``rx`` by ``ry`` at the first ``y`` and
    the middle ``z`` layer (the paper's grid), ``x`` by ``y`` at ``z`` and the middle ``rz``
    layer (a planar mechanism's)."""
    coords = summary["grid"]["coords"]
    layers = summary.get("layers") or {}
    spread = layers.get("max_rel_diff_cond_Jdh")
    invariant = (
        f" ({coords[1]} changes no Jacobian)"
        if spread is not None and spread <= LAYER_INVARIANCE
        else ""
    )
    return (
        f"Maps show {coords[2]} by {coords[3]} at the first {coords[0]} and the middle "
        f"{coords[1]} layer{invariant}."
    )


def report_markdown(summary: SweepSummary, files: list[str]) -> str:
    """``report.md``: the figures and the numbers of the study in words."""
    lines = [
        f"# Workspace sweep of {Path(summary['model']).name}",
        "",
        f"Engine `{summary['engine']}`, motion {summary['motion']}, extended selection "
        f"`{summary['selection']}`. "
        "Grid: "
        + ", ".join(
            _axis_text(c, summary["grid"][f"{c}_{'deg' if _is_angle(c) else 'm'}"])
            for c in reversed(_grid_coords(summary["grid"]))
        )
        + f": {summary['grid']['n_poses']} poses per unit.",
    ]
    if summary["interrupted"]:
        done = ", ".join(
            f"{pu['n_finished']} of {pu['n_poses']} in {u}" for u, pu in summary["per_unit"].items()
        )
        lines += [
            "",
            f"**The sweep was interrupted ({summary['interrupted']}): {done} poses were "
            "finished; the others are marked `skipped` and every number below is of the "
            "finished poses only.**",
        ]
    lines += ["", "| index | unit | min | median | max |", "|---|---|---|---|---|"]
    for unit, pu in summary["per_unit"].items():
        for name in ("cond_G", "cond_Jdh", "lci"):
            st = pu[name]
            lines.append(
                f"| {name} | {unit} | {fmt(st['min'])} | {fmt(st['median'])} | {fmt(st['max'])} |"
            )
    lines += [
        "",
        "| unit | poses finished | GCI (mean LCI of J_dh) | GTI (mean LTI) | singular | "
        "unreachable | inverse | direct | constraint |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for unit, pu in summary["per_unit"].items():
        share = pu["share_singularity"]
        lines.append(
            f"| {unit} | {pu['n_finished']} of {pu['n_poses']} | {fmt(pu['gci'])} | "
            f"{fmt(pu['gti'])} | {100 * pu['share_singular']:.2f} % | "
            f"{100 * pu['share_unreachable']:.2f} % | {100 * share['inverse']:.2f} % | "
            f"{100 * share['direct']:.2f} % | {100 * share['constraint']:.2f} % |"
        )
    ui = summary.get("unit_invariance")
    if ui:
        ratio = ui["cond_G_ratio_mm_over_m"]
        lines += [
            "",
            "## Unit invariance",
            "",
            f"- cond(J_dh): largest relative difference mm vs m over all regular poses: "
            f"**{fmt(ui['cond_Jdh_max_rel_diff_mm_vs_m'], 3)}** (round-off): J_dh is "
            "dimensionally homogeneous.",
            f"- cond(G): the ratio mm/m ranges from {fmt(ratio['min'])} to {fmt(ratio['max'])} "
            f"(median {fmt(ratio['median'])}): the conventional index depends on the length unit.",
        ]
    layers = summary.get("layers") or {}
    layer, spread = layers.get("coordinate", "z"), layers.get("max_rel_diff_cond_Jdh")
    if spread is not None:
        lines += [
            f"- {layer} changes no Jacobian: cond(J_dh) differs across the {layer} layers by at "
            f"most {fmt(spread, 3)} (relative)."
            if spread <= LAYER_INVARIANCE
            else f"- cond(J_dh) changes with {layer}: it differs across the {layer} layers by up "
            f"to {fmt(spread, 3)} (relative)."
        ]
    sel = summary.get("selection_study")
    if sel:
        lines += [
            "",
            "## Choice of the extended selection",
            "",
            f"{sel['n_valid_selections']} valid square selections (enumerated at a regular pose). "
            "Over the "
            f"workspace their GCI ranges from {fmt(sel['gci']['min'])} to "
            f"{fmt(sel['gci']['max'])} and their "
            f"median cond(J_dh) from {fmt(sel['median_cond_Jdh']['min'])} to "
            f"{fmt(sel['median_cond_Jdh']['max'])}. Best: `{sel['best']}`; worst: `{sel['worst']}`."
            + (f" ({sel['note']}.)" if sel.get("note") else ""),
            "",
            "The paper's claim that another choice gives the same result "
            + (
                "**holds** here."
                if sel["same_result_claim_holds"]
                else "**does not hold**: valid selections give different condition numbers "
                "(erratum 4). "
                f"Each is unit-invariant (max relative difference mm vs m "
                f"{fmt(sel['each_unit_invariant_max_rel_diff'], 3)})."
            ),
        ]
    lines += ["", "## Figures", ""] + [f"![{f}]({f})" for f in files if f.endswith(".png")]
    lines += [
        "",
        "Magenta: singular poses (G^T or J_dh loses rank), pink where the class is inverse "
        "(type I), purple where it is direct (type II), brown: constraint-singular; grey: "
        "unreachable; cyan: outside "
        "the joint limits; orange: selection "
        "invalid; red: error; light blue: skipped (not computed). "
        + _maps_caption(summary)
        + " Both cond(G) maps share one colour scale.",
        "",
    ]
    return "\n".join(lines)


def _tables(result: SweepResult, tmp: Path) -> list[str]:
    """Write ``sweep.csv``; a chunked sweep's parts merged instead, or its Parquet dataset
    (already in place) named."""
    if result.written is not None:
        return result.written.install(tmp)
    write_csv(result, tmp / CSV_NAME)
    return [CSV_NAME]


def write_outputs(result: SweepResult, out: PathLike) -> SweepSummary:
    """Write CSV, summary.json, PNGs and report.md into ``out`` atomically. Returns the summary."""
    with atomic_folder(out, prefix=".sweep-") as tmp:
        # the CSV is formatted by Arrow's kernels, which release the GIL: it is written in a
        # thread while the maps are drawn (two cores: the CSV costs no wall time)
        with ThreadPoolExecutor(1) as pool:
            table = pool.submit(_tables, result, tmp)
            maps = plot_maps(result, tmp)
            files = table.result() + maps
        if result.selection_study:
            write_selection_csv(result, tmp / SELECTIONS_NAME)
            files.append(SELECTIONS_NAME)
        summary = summarize(result)
        summary["files"] = files + [SUMMARY_NAME, REPORT_NAME]
        (tmp / SUMMARY_NAME).write_text(dumps(summary))
        (tmp / REPORT_NAME).write_text(report_markdown(summary, files))
    return summary
