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

import os
import tempfile
from typing import TYPE_CHECKING, Mapping, Sequence

import numpy as np

from pm_dhj.core.conventions import POSE_COORDS
from pm_dhj.io.tables import csv_columns, unit_rows

if TYPE_CHECKING:  # annotations only
    from pathlib import Path

    import pyarrow
    from numpy.typing import NDArray

    from pm_dhj.io.tables import SweepTable


PARQUET_NAME = "sweep.parquet"
PARQUET_BLOCK_ROWS = 1 << 16
"""Rows a file holds at most where a whole in-memory result is written (:func:`write_parquet`)."""
TEXT_COLUMNS = ("unit", "status", "singularity", "problem")


def parquet_table(
    unit: str,
    asked: NDArray[np.float64],
    data: Mapping[str, NDArray[np.generic]],
    problems: Sequence[str] | NDArray[np.object_],
    driven: Sequence[int],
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
    return pa.Table.from_arrays(arrays, names=names)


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
    names = []
    for unit in result.units:
        asked, data, problems = unit_rows(result, unit)
        for k, a in enumerate(range(0, len(asked), PARQUET_BLOCK_ROWS)):
            part = slice(a, a + PARQUET_BLOCK_ROWS)
            block = {name: value[part] for name, value in data.items()}
            table = parquet_table(unit, asked[part], block, problems[part], driven)
            names.append(write_part(table, folder, unit, k))
    return names
