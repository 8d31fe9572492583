"""Design study: rank architecture parameters by a unit-independent index.

Every design of a parameter grid (the closed-form model of a bundled mechanism, so the math is
batched over the workspace poses) is evaluated over one workspace in every length unit. The
index to rank by is the GCI of ``J_dh`` (mean LCI over the reachable poses; singular poses
count 0). The GCI of ``G`` is computed alongside to show what a unit-dependent index does to
the ranking: its best design may change with the unit, the one of ``J_dh`` cannot.
"""
import itertools
from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from .dhj import global_conditioning_index
from .engines import ANALYTIC
from .errors import InputError
from .pipeline import evaluate
from .units import length_scale

METRICS = ("gci_Jdh", "gci_G", "median_cond_Jdh", "reach", "singular")


@dataclass
class DesignStudy:
    """Designs (D, P) in SI and, per unit, metric name -> array (D,)."""

    mechanism: str
    parameters: tuple
    designs: np.ndarray
    units: tuple
    metrics: dict
    n_poses: int
    selection: str

    def best(self, unit, index="gci_Jdh", min_reach=1.0):
        """Index of the design with the largest ``index`` among those reaching at least
        ``min_reach`` of the workspace (``None`` if none does)."""
        values = np.where(self.metrics[unit]["reach"] >= min_reach - 1e-12, self.metrics[unit][index], -np.inf)
        return int(np.argmax(values)) if np.isfinite(values).any() else None

    def design(self, k):
        """Design ``k`` as a dict parameter -> value (SI)."""
        return dict(zip(self.parameters, self.designs[k].tolist()))


def design_grid(mechanism, parameters):
    """Cartesian product of ``parameters`` (name -> values in SI) for ``mechanism``."""
    cls = ANALYTIC.get(mechanism)
    if cls is None:
        raise InputError(f"no closed-form model named {mechanism!r}; use one of {', '.join(ANALYTIC)}")
    allowed = cls.geometry_fields()
    if not parameters:
        raise InputError(f"give at least one parameter range to study; {mechanism} has {', '.join(allowed)}")
    for name, values in parameters.items():
        if name not in allowed:
            raise InputError(f"{name!r} is no design parameter of {mechanism} ({', '.join(allowed)})")
        values = np.atleast_1d(np.asarray(values, dtype=float))
        if not values.size or not np.all(values > 0):
            raise InputError(f"{name}: design values must be positive lengths, got {values.tolist()}")
    names = tuple(parameters)
    designs = np.array(list(itertools.product(*(np.atleast_1d(np.asarray(parameters[n], float)) for n in names))))
    return cls, names, designs


def workspace_poses(grid):
    """All poses (N, 6) of a :class:`~pm_dhj.sweep.Grid`, SI."""
    y, z, rx, ry = np.meshgrid(grid.y, grid.z, grid.rx, grid.ry, indexing="ij")
    poses = np.zeros(y.shape + (6,))
    poses[..., 1], poses[..., 2], poses[..., 3], poses[..., 4] = y, z, rx, ry
    return poses.reshape(-1, 6)


def _metrics(ev):
    reach = ev.reachable
    finite = ev.cond_Jdh[(ev.status == "ok")]
    with np.errstate(divide="ignore"):
        lci_g = np.where(reach, 1.0 / ev.cond_G, np.nan)
    return {"gci_Jdh": global_conditioning_index(ev.lci, reach),
            "gci_G": global_conditioning_index(lci_g, reach),
            "median_cond_Jdh": float(np.median(finite)) if finite.size else float("nan"),
            "reach": float(reach.mean()), "singular": float((ev.status == "singular").mean())}


def design_study(mechanism="2pus-2prs", parameters=None, grid=None, units=("m", "mm"), selection=None,
                 progress=True):
    """Evaluate every design of ``parameters`` over ``grid`` in every unit.

    Parameters
    ----------
    mechanism : str
        A bundled mechanism with a closed-form model (``pm_dhj.engines.ANALYTIC``).
    parameters : dict
        Parameter name (``ra``, ``rb``, ``l``, ``h``) -> values in SI; the others keep their
        defaults. The study takes their Cartesian product.
    grid : Grid or dict, optional
        The workspace (default: the sweep's Table 1 grid).
    """
    from .sweep import as_grid

    cls, names, designs = design_grid(mechanism, parameters)
    poses = workspace_poses(as_grid(grid))
    metrics = {u: {m: np.full(len(designs), np.nan) for m in METRICS} for u in units}
    used = selection
    for k, values in enumerate(tqdm(designs, desc="designs", disable=not progress, leave=False)):
        model = cls(**dict(zip(names, values)))
        used = selection or model.default_selection
        for unit in units:
            scale = length_scale(unit)
            ev = evaluate(model.scaled(scale), poses * np.r_[[scale] * 3, [1.0] * 3], used)
            for name, value in _metrics(ev).items():
                metrics[unit][name][k] = value
    return DesignStudy(mechanism, names, designs, tuple(units), metrics, len(poses), used)


def summarize(study, min_reach=1.0):
    """Best designs by each index in each unit, and whether the unit changes them."""
    out = {"mechanism": study.mechanism, "parameters": list(study.parameters), "n_designs": len(study.designs),
           "n_poses": study.n_poses, "selection": study.selection, "min_reach": min_reach, "best": {}}
    for unit in study.units:
        out["best"][unit] = {}
        for index in ("gci_Jdh", "gci_G"):
            k = study.best(unit, index, min_reach)
            out["best"][unit][index] = None if k is None else {
                "design": study.design(k), **{m: float(study.metrics[unit][m][k]) for m in METRICS}}
    if len(study.units) > 1:
        a, b = study.units[:2]
        pick = {i: [study.best(u, i, min_reach) for u in (a, b)] for i in ("gci_Jdh", "gci_G")}
        both = np.isfinite(study.metrics[a]["gci_Jdh"]) & np.isfinite(study.metrics[b]["gci_Jdh"])
        rel = np.abs(study.metrics[a]["gci_Jdh"][both] - study.metrics[b]["gci_Jdh"][both]) / \
            np.maximum(study.metrics[a]["gci_Jdh"][both], 1e-300)
        out["unit_dependence"] = {
            "best_by_gci_Jdh_same_in_both_units": pick["gci_Jdh"][0] == pick["gci_Jdh"][1],
            "best_by_gci_G_same_in_both_units": pick["gci_G"][0] == pick["gci_G"][1],
            "gci_Jdh_max_rel_diff": float(rel.max()) if rel.size else None,
        }
    return out


def write_outputs(study, out, min_reach=1.0):
    """``designs.csv`` (one row per design), ``design_summary.json`` and ``designs.png``,
    written into a temporary folder and moved into ``out``. Returns the summary."""
    import csv
    import json
    import os
    import shutil
    import tempfile
    from pathlib import Path

    from .cli import to_jsonable

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".designs-", dir=out))
    try:
        with open(tmp / "designs.csv", "w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow([f"{p}_m" for p in study.parameters]
                            + [f"{m}_{u}" for u in study.units for m in METRICS])
            for k, values in enumerate(study.designs):
                writer.writerow([repr(float(v)) for v in values]
                                + [repr(float(study.metrics[u][m][k])) for u in study.units for m in METRICS])
        _plot(study, tmp / "designs.png")
        summary = summarize(study, min_reach)
        summary["files"] = ["designs.csv", "designs.png", "design_summary.json"]
        (tmp / "design_summary.json").write_text(json.dumps(to_jsonable(summary), indent=1) + "\n")
        for name in summary["files"]:
            os.replace(tmp / name, out / name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return summary


def _plot(study, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(study.units), figsize=(5.2 * len(study.units), 4.4), dpi=100, squeeze=False,
                             layout="constrained")
    for ax, unit in zip(axes[0], study.units):
        m = study.metrics[unit]
        ax.scatter(m["gci_G"], m["gci_Jdh"], s=12)
        for index, color, label in (("gci_Jdh", "red", "best by GCI(J_dh)"), ("gci_G", "orange", "best by GCI(G)")):
            k = study.best(unit, index)
            if k is not None:
                ax.scatter([m["gci_G"][k]], [m["gci_Jdh"][k]], s=90, facecolors="none", edgecolors=color,
                           label=label)
        ax.set_xlabel(f"GCI of G, lengths in {unit}")
        ax.set_ylabel("GCI of J_dh (unit-free)")
        ax.set_title(f"{len(study.designs)} designs of {study.mechanism} ({unit})")
        ax.legend(fontsize=8)
    fig.savefig(path)
    plt.close(fig)
