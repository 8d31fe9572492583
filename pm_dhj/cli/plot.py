"""CLI, ``pm-dhj plot``: the maps of a sweep's Parquet dataset, one slice at a time.

A grid has four axes: the maps run over the last two, at one value of each of the first two
(the outer axis and the layers). ``--slice COORD=VALUE`` picks those values; only the rows of
that slice are read from the dataset (a filter pushed into the Parquet scan), so a grid of
millions of poses is drawn with the memory of one map.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from pm_dhj.core.errors import InputError
from pm_dhj.core.units import parse_range
from pm_dhj.io.atomic import atomic_folder, check_output_folder
from pm_dhj.io.parquet import PARQUET_NAME, dataset_grid, read_slice
from pm_dhj.reports.sweep_report import plot_maps
from pm_dhj.study.grid import Grid
from pm_dhj.study.sweep import SweepResult

MAP_COLUMNS = ("status", "cond_G", "cond_Jdh", "lti", "singularity")


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "plot", help="maps of a sweep's Parquet dataset, one slice of its grid at a time"
    )
    p.add_argument(
        "dataset",
        metavar="DATASET",
        help="a sweep.parquet folder (pm-dhj sweep --format parquet), or the --out folder "
        "holding it",
    )
    p.add_argument(
        "--slice",
        action="append",
        default=[],
        metavar="COORD=VALUE",
        help="the value of one of the grid's two outer axes (repeatable; e.g. rz=0, "
        "z=150mm); default: the first outer value, the middle layer",
    )
    p.add_argument("--out", default="plot_out", help="output folder (default ./plot_out)")
    p.set_defaults(func=run)


def dataset_folder(text: str) -> Path:
    """The dataset folder: ``text``, or ``text/sweep.parquet`` where that exists."""
    path = Path(text)
    if (path / PARQUET_NAME).is_dir():
        path = path / PARQUET_NAME
    if not path.is_dir():
        raise InputError(f"dataset={text!r}: no such folder", param="dataset")
    return path


def slice_values(
    items: Sequence[str], coords: Sequence[str], axes: Sequence[Sequence[float]]
) -> dict[str, float]:
    """``{coord: SI value}`` of the grid's first two axes: the values given (each snapped to
    the grid value it names, within 1e-9 of the axis' span), the defaults for the others."""
    fixed = {coords[0]: axes[0][0], coords[1]: axes[1][len(axes[1]) // 2]}
    for item in items:
        coord, sep, text = str(item).partition("=")
        coord = coord.strip()
        if not sep or coord not in coords[:2]:
            raise InputError(
                f"--slice {item!r}: write COORD=VALUE with COORD one of the grid's outer "
                f"axes ({coords[0]}, {coords[1]}; the maps run over {coords[2]} and "
                f"{coords[3]})"
            )
        kind = "angle" if coord.startswith("r") else "length"
        value = float(parse_range(text, kind, f"--slice {coord}")[0])
        values = np.asarray(axes[coords.index(coord)], dtype=float)
        k = int(np.argmin(np.abs(values - value)))
        span = max(float(np.ptp(values)), float(np.abs(values).max()), 1e-300)
        if abs(values[k] - value) > 1e-9 * span:
            raise InputError(
                f"--slice {item!r}: {coord} = {value:g} (SI) is no value of the grid's axis "
                f"({', '.join(f'{v:g}' for v in values[:12])}{' ...' if len(values) > 12 else ''})"
            )
        fixed[coord] = float(values[k])
    return fixed


def sliced_result(folder: Path, fixed: Mapping[str, float], meta: dict) -> SweepResult:
    """A :class:`~pm_dhj.study.sweep.SweepResult` of one slice (the map columns only), for
    the sweep report's map drawing."""
    coords, axes = meta["coords"], meta["axes"]
    grid = Grid([fixed[coords[0]]], [fixed[coords[1]]], axes[2], axes[3], coords=coords)
    shape = grid.shape
    units = [u for u in ("m", "mm") if _has_unit(folder, fixed, u)]
    if not units:
        raise InputError(f"dataset={str(folder)!r}: no row of this slice", param="dataset")
    data: dict[str, dict[str, np.ndarray]] = {}
    for unit in units:
        columns = read_slice(folder, fixed, MAP_COLUMNS + tuple(coords[2:]), unit)
        n = len(columns["status"])
        if n != grid.size:
            raise InputError(
                f"dataset={str(folder)!r}: the slice has {n} rows of {unit}, the grid's map "
                f"{grid.size}; finish the sweep (pm-dhj sweep --resume)",
                param="dataset",
            )
        # each row to its cell by its map coordinates (whatever order the scan gave)
        cell = np.zeros(n, dtype=np.int64)
        for k, coord in enumerate(coords[2:]):
            scale = 1000.0 if unit == "mm" and coord in ("x", "y", "z") else 1.0
            where = {float(v) * scale: j for j, v in enumerate(axes[2 + k])}
            found = [where.get(float(v), -1) for v in columns[coord]]
            cell = cell * shape[2 + k] + np.asarray(found, dtype=np.int64)
        if (cell < 0).any() or len(np.unique(cell)) != n:
            raise InputError(
                f"dataset={str(folder)!r}: its rows are not the grid its metadata names",
                param="dataset",
            )
        data[unit] = {}
        for name in MAP_COLUMNS:
            values = np.empty(n, dtype=columns[name].dtype)
            values[cell] = columns[name]
            data[unit][name] = values.reshape(shape)
    return SweepResult(grid, tuple(units), "", "", str(folder), "", 0, data, {u: {} for u in units})


def _has_unit(folder, fixed, unit):
    return len(read_slice(folder, fixed, ["unit"], unit)["unit"]) > 0


def run(args: argparse.Namespace) -> int:
    folder = dataset_folder(args.dataset)
    check_output_folder(args.out)
    meta = dataset_grid(folder)
    fixed = slice_values(args.slice, meta["coords"], meta["axes"])
    result = sliced_result(folder, fixed, meta)
    with atomic_folder(args.out, prefix=".plot-") as tmp:
        files = plot_maps(result, tmp)
    where = ", ".join(f"{c}={v:g}" for c, v in fixed.items())
    print(f"wrote {', '.join(files)} to {args.out} (slice {where}, SI)")
    return 0
