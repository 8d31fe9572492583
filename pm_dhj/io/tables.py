"""Output stage, tables: the CSV files of sweeps, selection studies and design studies."""

from __future__ import annotations

import csv
import io
import os
from concurrent.futures import ThreadPoolExecutor
from typing import TYPE_CHECKING, Any, Mapping, Optional, Protocol, Sequence, cast

import numpy as np

from pm_dhj.core.conventions import POSE_COORDS
from pm_dhj.io.atomic import replacing_file

if TYPE_CHECKING:  # annotations only
    from pathlib import Path
    from types import ModuleType

    import pyarrow
    from numpy.typing import ArrayLike, NDArray


CSV_NAME, SELECTIONS_NAME = "sweep.csv", "selections.csv"


class TableGrid(Protocol):
    """The grid of a sweep as the tables read it (:class:`pm_dhj.study.grid.Grid`)."""

    @property
    def shape(self) -> tuple[int, ...]:
        """Points per axis."""

    @property
    def coords(self) -> tuple[str, ...]:
        """The pose coordinates the grid drives."""

    @property
    def axes(self) -> tuple[NDArray[np.float64], ...]:
        """The values of each axis (SI)."""

    def poses(self) -> NDArray[np.float64]:
        """The poses (SI), shape ``shape + (6,)``."""


class SweepTable(Protocol):
    """A sweep result as ``sweep.csv`` reads it (:class:`pm_dhj.study.sweep.SweepResult`;
    the tables sit below the study, so they name what they read, not the class)."""

    @property
    def grid(self) -> TableGrid:
        """The poses asked."""

    @property
    def units(self) -> tuple[str, ...]:
        """The length units, one block of rows each."""

    @property
    def n_actuated(self) -> int:
        """Actuators: the ``q``, ``iti`` and ``oti`` columns."""

    @property
    def data(self) -> Mapping[str, Mapping[str, NDArray[Any]]]:
        """``data[unit][name]``: an array of shape ``grid.shape + (...)``."""

    @property
    def problems(self) -> Mapping[str, Mapping[tuple[int, ...], str]]:
        """``problems[unit][index]``: the problem of a pose (none where absent)."""


class SelectionTable(Protocol):
    """A sweep's selection study as ``selections.csv`` reads it."""

    @property
    def units(self) -> tuple[str, ...]:
        """The length units."""

    @property
    def selection_study(self) -> Optional[Sequence[Mapping[str, object]]]:
        """One record per selection: ``selection``, ``unit -> statistics``,
        ``max_rel_diff_units``."""


class DesignTable(Protocol):
    """A design study as ``designs.csv`` reads it (:class:`pm_dhj.study.designs.DesignStudy`)."""

    @property
    def parameters(self) -> tuple[str, ...]:
        """The design parameters' names (m)."""

    @property
    def designs(self) -> NDArray[np.float64]:
        """One row of parameter values per design."""

    @property
    def units(self) -> tuple[str, ...]:
        """The length units."""

    @property
    def metric_names(self) -> tuple[str, ...]:
        """The metrics, per unit."""

    @property
    def metrics(self) -> Mapping[str, Mapping[str, NDArray[np.float64]]]:
        """``metrics[unit][name]``: one value per design."""


def _cell(value):
    """Full precision for floats (``repr``), text otherwise."""
    return repr(float(value)) if isinstance(value, (float, np.floating)) else value


def csv_columns(n_act: int, dof: Optional[int] = None) -> list[str]:
    """Column names of ``sweep.csv`` (documented in the README); ``dof`` singular values of
    ``J_dh`` (default ``n_act``; fewer with redundant actuation)."""
    return (
        ["unit", "y", "z", "rx", "ry", "rx_deg", "ry_deg", "x", "rz", "status", "singular"]
        + [f"q{k + 1}" for k in range(n_act)]
        + ["cond_G", "cond_Jdh", "cond_fro_Jdh", "lci", "manipulability"]
        + [f"sv{k + 1}_Jdh" for k in range(n_act if dof is None else dof)]
        + ["lti"]
        + [f"iti{k + 1}" for k in range(n_act)]
        + [f"oti{k + 1}" for k in range(n_act)]
        + ["singularity", "problem"]
        + ["rz_deg"]  # added after the contract's columns: a degree column for every angle
    )


def _index_cell(value):
    """A transmission index: empty where it is not defined (never NaN in a CSV)."""
    return "" if not np.isfinite(value) else float(value)


def _csv_rows(result):
    """The rows of ``sweep.csv`` one by one (the reference the fast writer is tested against,
    and the writer where pyarrow is missing)."""
    for unit in result.units:
        d = result.data[unit]
        asked = result.grid.poses()
        driven = [k for k in range(6) if POSE_COORDS[k] in result.grid.coords]
        scale = np.array([1000.0 if unit == "mm" else 1.0] * 3 + [1.0] * 3)
        for idx in np.ndindex(result.grid.shape):
            # a coordinate the grid drives as asked, the others as the loops solved them
            pose = d["pose"][idx].copy()
            pose[driven] = (asked[idx] * scale)[driven]
            x, y, z, rx, ry, rz = pose
            yield (
                [
                    unit,
                    y,
                    z,
                    rx,
                    ry,
                    np.degrees(rx),
                    np.degrees(ry),
                    x,
                    rz,
                    d["status"][idx],
                    int(d["status"][idx] == "singular"),
                ]
                + list(d["q"][idx])
                + [
                    d[k][idx]
                    for k in ("cond_G", "cond_Jdh", "cond_fro_Jdh", "lci", "manipulability")
                ]
                + list(d["sv_Jdh"][idx])
                + [_index_cell(d["lti"][idx])]
                + [_index_cell(v) for v in d["iti"][idx]]
                + [_index_cell(v) for v in d["oti"][idx]]
                + [d["singularity"][idx]]
                + [result.problems[unit].get(idx, "")]
                + [np.degrees(rz)]
            )


def write_csv_rows(result: SweepTable, path: Path) -> None:
    """``sweep.csv`` written row by row with :mod:`csv` (about 60 us a row): the reference of
    :func:`write_csv`, which writes the same bytes column by column."""
    with replacing_file(path, newline="") as fh:
        writer = csv.writer(fh)
        dof = result.data[result.units[0]]["sv_Jdh"].shape[-1]
        writer.writerow(csv_columns(result.n_actuated, dof))
        for row in _csv_rows(result):
            writer.writerow([_cell(v) for v in row])


CSV_BLOCK_ROWS = 1 << 16
"""Rows formatted at a time by :func:`write_csv` (bounds its memory: about 40 MB a block)."""


def _pyarrow():
    """``(pyarrow, pyarrow.compute)``, or None where pyarrow is not installed."""
    try:
        import pyarrow as pa
        import pyarrow.compute as pc
    except ImportError:  # the row-by-row writer gives the same bytes, slower
        return None
    return pa, pc


def float_text(values: ArrayLike, pa: ModuleType, pc: ModuleType) -> pyarrow.StringArray:
    """``repr(float(v))`` of every value, vectorised: a pyarrow string array.

    Arrow's float-to-text cast gives the shortest round-trip digits, as ``repr`` does, and the
    same text for every value but these, where its layout differs: whole numbers (Arrow
    ``1``, Python ``1.0``), magnitudes from 1e-10 to 1e-4 (``0.00001`` and ``1e-7`` against
    ``1e-05`` and ``1e-07``) and from 1e10 to 1e16 (``1e+10`` against ``10000000000.0``).
    Those are written by ``repr``, once per distinct value (in a sweep they are few: grid
    values, zeros).

    Parameters
    ----------
    values : array_like of float
    pa, pc : module
        ``pyarrow`` and ``pyarrow.compute``.
    """
    v = np.ascontiguousarray(values, dtype=float).ravel()
    text = pa.array(v).cast(pa.string())  # shortest digits; nan, inf, -inf as Python has them
    with np.errstate(invalid="ignore"):
        mag = np.abs(v)
        special = (mag < 1e16) & ((np.floor(v) == v) | (mag >= 1e10) | (mag > 1e-10) & (mag < 1e-4))
    if not special.any():
        return text
    # distinct by bit pattern: 0.0 and -0.0 are two texts
    distinct, codes = np.unique(v[special].view(np.int64), return_inverse=True)
    cells = pa.array([repr(x) for x in distinct.view(np.float64).tolist()], pa.string())
    return pc.replace_with_mask(text, pa.array(special), cells.take(pa.array(codes.ravel())))


def _quoted(value: object) -> str:
    """``value`` as :func:`csv.writer` writes it inside a row (quoted where it must be)."""
    buffer = io.StringIO()
    csv.writer(buffer).writerow([value, "x"])
    return buffer.getvalue()[: -len(",x\r\n")]


def _text_column(values: ArrayLike, pa: ModuleType) -> pyarrow.StringArray:
    """Text cells (``csv`` quoting) of an object array: each distinct value quoted once."""
    flat = np.asarray(values, dtype=object).ravel()
    distinct, codes = np.unique(flat.astype(str), return_inverse=True)
    cells = [_quoted(text) for text in distinct.tolist()]
    return pa.array(cells, pa.string()).take(pa.array(codes.ravel().astype(np.int64)))


def csv_block(
    unit: str,
    asked: NDArray[np.float64],
    data: Mapping[str, NDArray[Any]],
    problems: Sequence[str] | NDArray[np.object_],
    driven: Sequence[int],
) -> bytes:
    """Rows of ``sweep.csv`` (``\\r\\n`` ended), formatted column by column with pyarrow.

    Parameters
    ----------
    unit : str
        The rows' length unit (``m`` or ``mm``).
    asked : ndarray, shape (N, 6)
        The poses asked (SI): the coordinates the grid drives are written as asked.
    data : dict
        ``name -> (N, ...)`` array of the rows (``SweepResult.data[unit]``, flattened).
    problems : sequence of str
        Each row's problem text (``""`` if none).
    driven : sequence of int
        Pose coordinates (0..5) the grid drives.

    Returns
    -------
    bytes
        The same bytes as :func:`csv.writer` writes for these rows (:func:`write_csv_rows`).
    """
    found = _pyarrow()
    if found is None:
        raise ImportError("csv_block needs pyarrow")
    pa, pc = found
    scale = np.array([1000.0 if unit == "mm" else 1.0] * 3 + [1.0] * 3)
    pose = np.array(data["pose"], dtype=float).reshape(-1, 6)
    n = len(pose)
    driven = list(driven)
    pose[:, driven] = (np.asarray(asked, dtype=float).reshape(-1, 6) * scale)[:, driven]
    status = np.asarray(data["status"], dtype=object).ravel()

    def block(*arrays):
        return [np.asarray(x, dtype=float).reshape(n, -1) for x in arrays]

    # every number column, in the CSV's order, formatted in one pass (column after column)
    parts = block(
        pose[:, [1, 2, 3, 4]],
        np.degrees(pose[:, [3, 4]]),
        pose[:, [0, 5]],
        data["q"],
        *(data[k] for k in ("cond_G", "cond_Jdh", "cond_fro_Jdh", "lci", "manipulability")),
        data["sv_Jdh"],
        data["lti"],
        data["iti"],
        data["oti"],
        np.degrees(pose[:, 5]),
    )
    numbers = np.concatenate(parts, axis=1)
    # transmission indices (lti, iti, oti): empty where not defined
    first = sum(p.shape[1] for p in parts[:-4])
    index = np.zeros(numbers.shape[1], dtype=bool)
    index[first : numbers.shape[1] - 1] = True
    empty = (~np.isfinite(numbers) & index).T.ravel()
    text = float_text(numbers.T, pa, pc)
    if empty.any():
        text = pc.if_else(pa.array(empty), "", text)
    cells = [text.slice(k * n, n) for k in range(numbers.shape[1])]
    columns = (
        [pa.array([_quoted(unit)] * n, pa.string())]
        + cells[:8]
        + [_text_column(status, pa), pc.if_else(pa.array(status == "singular"), "1", "0")]
        + cells[8:-1]
        + [_text_column(data["singularity"], pa), _text_column(problems, pa)]
        + cells[-1:]
    )
    columns[-1] = pc.binary_join_element_wise(columns[-1], pa.scalar("\r\n"), "")
    lines = pc.binary_join_element_wise(*columns, ",")
    return _joined_bytes(lines)


def _joined_bytes(lines: pyarrow.StringArray) -> bytes:
    """The values of a pyarrow string array, end to end (its data buffer, no Python strings)."""
    if not len(lines):
        return b""
    offsets = np.frombuffer(lines.buffers()[1], dtype=np.int32)[lines.offset :]
    start, stop = int(offsets[0]), int(offsets[len(lines)])
    return lines.buffers()[2].to_pybytes()[start:stop]


def unit_rows(result: SweepTable, unit: str) -> tuple:
    """``(asked, data, problems)`` of ``unit``'s rows in the CSV's order (the grid's C order)."""
    shape = result.grid.shape
    n = int(np.prod(shape))
    data = {
        name: np.asarray(value).reshape((n,) + np.shape(value)[len(shape) :])
        for name, value in result.data[unit].items()
    }
    problems = np.full(shape, "", dtype=object)
    for idx, message in result.problems[unit].items():
        problems[idx] = message
    return result.grid.poses().reshape(n, 6), data, problems.ravel()


def write_csv(result: SweepTable, path: Path) -> None:
    """Write ``sweep.csv`` (columns: :func:`csv_columns`) of a sweep result to ``path``.

    With pyarrow, rows are formatted a block of :data:`CSV_BLOCK_ROWS` at a time, column by
    column (about 0.2 s for the default sweep's 61,206 rows); the bytes are those of
    :func:`write_csv_rows` (Python's ``repr`` of every float, :mod:`csv`'s quoting). Without
    pyarrow, :func:`write_csv_rows` writes them.

    Parameters
    ----------
    result : SweepResult
    path : Path
    """
    if _pyarrow() is None:
        write_csv_rows(result, path)
        return
    driven = [k for k in range(6) if POSE_COORDS[k] in result.grid.coords]
    dof = result.data[result.units[0]]["sv_Jdh"].shape[-1]
    jobs = []
    for unit in result.units:
        asked, data, problems = unit_rows(result, unit)
        for a in range(0, len(asked), CSV_BLOCK_ROWS):
            part = slice(a, a + CSV_BLOCK_ROWS)
            block = {name: value[part] for name, value in data.items()}
            jobs.append((unit, asked[part], block, problems[part], driven))
    with replacing_file(path, newline="") as fh:
        csv.writer(fh).writerow(csv_columns(result.n_actuated, dof))
        fh.flush()
        # Arrow's kernels and NumPy's release the GIL: blocks are formatted on every core
        with ThreadPoolExecutor(max(1, min(len(jobs), os.cpu_count() or 1))) as pool:
            for text in pool.map(lambda job: csv_block(*job), jobs):
                fh.buffer.write(text)
        fh.buffer.flush()


def write_selection_csv(result: SelectionTable, path: Path) -> None:
    """``selections.csv``: one row per selection, its statistics per unit."""
    with replacing_file(path, newline="") as fh:
        writer = csv.writer(fh)
        cols = (
            ["selection"]
            + [
                f"{stat}_{u}"
                for u in result.units
                for stat in ("min", "median", "max", "gci", "invalid_poses")
            ]
            + ["max_rel_diff_units"]
        )
        writer.writerow(cols)
        for item in result.selection_study or ():
            stats = cast("Mapping[str, Mapping[str, object]]", item)
            writer.writerow(
                [item["selection"]]
                + [
                    stats[u][s]
                    for u in result.units
                    for s in ("min", "median", "max", "gci", "invalid_poses")
                ]
                + [item.get("max_rel_diff_units")]
            )


def write_design_csv(study: DesignTable, path: Path) -> None:
    """``designs.csv``: one row per design, parameters in m, then every metric per unit."""
    with replacing_file(path, newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(
            [f"{p}_m" for p in study.parameters]
            + [f"{m}_{u}" for u in study.units for m in study.metric_names]
        )
        for k, values in enumerate(study.designs):
            writer.writerow(
                [_cell(v) for v in values]
                + [_cell(study.metrics[u][m][k]) for u in study.units for m in study.metric_names]
            )
