"""Output stage, Parquet: a sweep's table as a Parquet dataset (``sweep.parquet/``).

The dataset has the columns of ``sweep.csv`` (:func:`~pm_dhj.io.tables.csv_columns`, same
names, same order), numbers as ``float64`` (``singular`` as ``int8``), text as strings; a
transmission index that is not defined (an empty cell in the CSV) is null. One file per chunk
of rows and unit, named so that the dataset's files sorted by name give the rows in the CSV's
order (every ``m`` row, then every ``mm`` row)::

    import pandas as pd
    table = pd.read_parquet("sweep_out/sweep.parquet")
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Mapping, Optional, Sequence

import numpy as np

from pm_dhj.core.conventions import POSE_COORDS
from pm_dhj.core.errors import InputError
from pm_dhj.io.tables import csv_columns, unit_rows

if TYPE_CHECKING:  # annotations only
    import pyarrow
    from numpy.typing import NDArray

    from pm_dhj.io.tables import SweepTable


PARQUET_NAME = "sweep.parquet"
PARQUET_BLOCK_ROWS = 1 << 16
"""Rows a file holds at most where a whole in-memory result is written (:func:`write_parquet`)."""
TEXT_COLUMNS = ("unit", "status", "singularity", "problem")
GRID_KEY = b"pm_dhj.grid"
"""Schema metadata key of a file's grid (coordinates and axes, SI)."""


def parquet_table(
    unit: str,
    asked: NDArray[np.float64],
    data: Mapping[str, NDArray[np.generic]],
    problems: Sequence[str] | NDArray[np.object_],
    driven: Sequence[int],
    grid: Optional[Mapping[str, object]] = None,
) -> pyarrow.Table:
    """Rows of the sweep's table as a pyarrow table (the CSV's columns, typed).

    Parameters
    ----------
    unit : str
        The rows' length unit (``m`` or ``mm``).
    asked : ndarray, shape (N, 6)
        The poses asked (SI): the coordinates the grid drives are given as asked.
    data : dict
        ``name -> (N, ...)`` array of the rows (``SweepResult.data[unit]``, flattened).
    problems : sequence of str
        Each row's problem text (``""`` if none).
    driven : sequence of int
        Pose coordinates (0..5) the grid drives.
    grid : dict, optional
        ``{"coords": [...], "axes": [[...], ...]}`` (SI): kept in the file's metadata
        (:data:`GRID_KEY`), where ``pm-dhj plot`` finds the grid to slice.
    """
    import pyarrow as pa

    scale = np.array([1000.0 if unit == "mm" else 1.0] * 3 + [1.0] * 3)
    pose = np.array(data["pose"], dtype=float).reshape(-1, 6)
    n = len(pose)
    driven = list(driven)
    pose[:, driven] = (np.asarray(asked, dtype=float).reshape(-1, 6) * scale)[:, driven]
    status = np.asarray(data["status"], dtype=object).ravel().astype(str)
    n_act = np.shape(data["q"])[-1]
    dof = np.shape(data["sv_Jdh"])[-1]

    def matrix(name):
        return np.asarray(data[name], dtype=float).reshape(n, -1)

    def index(values):  # a transmission index: null where it is not defined
        values = np.ascontiguousarray(values, dtype=float)
        return pa.array(values, pa.float64(), mask=~np.isfinite(values))

    x, y, z, rx, ry, rz = pose.T
    cols: dict[str, object] = {
        "unit": pa.array(np.full(n, unit)),
        "y": y,
        "z": z,
        "rx": rx,
        "ry": ry,
        "rx_deg": np.degrees(rx),
        "ry_deg": np.degrees(ry),
        "x": x,
        "rz": rz,
        "status": pa.array(status),
        "singular": pa.array((status == "singular").astype(np.int8)),
    }
    cols.update({f"q{k + 1}": matrix("q")[:, k] for k in range(n_act)})
    for name in ("cond_G", "cond_Jdh", "cond_fro_Jdh", "lci", "manipulability"):
        cols[name] = matrix(name)[:, 0]
    cols.update({f"sv{k + 1}_Jdh": matrix("sv_Jdh")[:, k] for k in range(dof)})
    cols["lti"] = index(matrix("lti")[:, 0])
    cols.update({f"iti{k + 1}": index(matrix("iti")[:, k]) for k in range(n_act)})
    cols.update({f"oti{k + 1}": index(matrix("oti")[:, k]) for k in range(n_act)})
    cols["singularity"] = pa.array(
        np.asarray(data["singularity"], dtype=object).ravel().astype(str)
    )
    cols["problem"] = pa.array(np.asarray(problems, dtype=object).ravel().astype(str))
    cols["rz_deg"] = np.degrees(rz)
    names = csv_columns(n_act, dof)
    arrays = [
        c if isinstance(c, pa.Array) else pa.array(np.ascontiguousarray(c, float), pa.float64())
        for c in (cols[name] for name in names)
    ]
    table = pa.Table.from_arrays(arrays, names=names)
    if grid is not None:
        table = table.replace_schema_metadata({GRID_KEY: json.dumps(dict(grid))})
    return table


def grid_metadata(coords: Sequence[str], axes: Sequence[NDArray[np.float64]]) -> dict:
    """The grid as :func:`parquet_table` keeps it (floats as JSON: exact round trip)."""
    return {"coords": list(coords), "axes": [np.asarray(a, float).tolist() for a in axes]}


def part_name(unit: str, chunk: int) -> str:
    """The prefix of a chunk's file: sorted by name, files give the CSV's row order."""
    return f"part-{unit}-{chunk:08d}-"


def write_part(table: pyarrow.Table, folder: Path, unit: str, chunk: int) -> str:
    """Write ``table`` as one Parquet file in ``folder`` under a new random name (``O_EXCL``:
    never through a link); returns its name."""
    import pyarrow.parquet as pq

    fd, path = tempfile.mkstemp(prefix=part_name(unit, chunk), suffix=".parquet", dir=folder)
    with os.fdopen(fd, "wb") as fh:
        pq.write_table(table, fh)
    return os.path.basename(path)


def write_parquet(result: SweepTable, folder: Path) -> list[str]:
    """Write an in-memory sweep result as a Parquet dataset in ``folder`` (created; it must
    not hold files of its own): files of at most :data:`PARQUET_BLOCK_ROWS` rows. Returns the
    file names."""
    os.makedirs(folder, exist_ok=False)
    driven = [k for k in range(6) if POSE_COORDS[k] in result.grid.coords]
    names, meta = [], grid_metadata(result.grid.coords, result.grid.axes)
    for unit in result.units:
        asked, data, problems = unit_rows(result, unit)
        for k, a in enumerate(range(0, len(asked), PARQUET_BLOCK_ROWS)):
            part = slice(a, a + PARQUET_BLOCK_ROWS)
            block = {name: value[part] for name, value in data.items()}
            table = parquet_table(unit, asked[part], block, problems[part], driven, meta)
            names.append(write_part(table, folder, unit, k))
    return names


def dataset_grid(folder: Path) -> dict:
    """The grid a sweep's Parquet dataset covers (:func:`grid_metadata`), from its files'
    metadata; an InputError naming ``folder`` where it is no such dataset."""
    import pyarrow.parquet as pq

    files = sorted(p for p in Path(folder).glob("*.parquet") if p.is_file())
    meta = pq.read_schema(files[0]).metadata if files else None
    if not meta or GRID_KEY not in meta:
        raise InputError(
            f"dataset={str(folder)!r}: no sweep's Parquet dataset (write one with "
            "format='parquet')",
            param="dataset",
        )
    return dict(json.loads(meta[GRID_KEY]))


def read_slice(
    folder: Path, fixed: Mapping[str, float], names: Sequence[str], unit: str
) -> dict[str, NDArray[np.generic]]:
    """The columns ``names`` of the rows of ``unit`` where each coordinate of ``fixed`` has
    its value (SI, exactly a grid value), in the table's order: only those rows are read
    (a filter pushed into the Parquet scan)."""
    import pyarrow.dataset as ds

    scale = 1000.0 if unit == "mm" else 1.0
    where = ds.field("unit") == unit
    for coord, value in fixed.items():
        written = float(value) * (scale if coord in ("x", "y", "z") else 1.0)
        where = where & (ds.field(coord) == written)
    files = sorted(str(p) for p in Path(folder).glob("*.parquet") if p.is_file())
    table = ds.dataset(files, format="parquet").to_table(columns=list(names), filter=where)
    out = {}
    for name in names:
        column = table.column(name)
        if name in TEXT_COLUMNS:
            out[name] = np.array(column.to_pylist(), dtype=object)
        else:
            out[name] = column.to_numpy(zero_copy_only=False).astype(float)
    return out
