"""Study stage, chunked sweeps: chunks of grid rows computed AND written where they run.

A chunk is a run of consecutive grid rows (C order of the first three axes: a contiguous block
of ``sweep.csv``'s rows in each unit). Its job (:func:`run_chunk`, in a worker process, a Dask
worker or this process) evaluates the rows, writes the chunk's rows of each unit as one file
(CSV text, the bytes :func:`~pm_dhj.io.tables.csv_block` gives, or a Parquet file), and sends
back only the columns the summary and the maps read (:data:`LIGHT`: about 60 bytes a pose and
unit instead of 4 KiB). The parent writes a manifest after every chunk (the grid's fingerprint
and each chunk's files), so an interrupted run resumes (``resume=True``) with the chunks it
has. ``sweep.csv`` is the header and the chunks' parts end to end, in order: the bytes of the
single writer. The summary is computed from the chunks' columns merged over the grid, with
the same function as an in-memory sweep: the same numbers.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import pickle
import re
import shutil
import stat
import tempfile
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Callable, ContextManager, Optional, Protocol

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.conventions import POSE_COORDS
from pm_dhj.core.errors import InputError
from pm_dhj.core.processes import Terminated
from pm_dhj.core.progress import progress_bar
from pm_dhj.core.statuses import Status
from pm_dhj.io.atomic import atomic_write_text
from pm_dhj.io.parquet import PARQUET_NAME, grid_metadata, parquet_table, write_part
from pm_dhj.io.tables import CSV_NAME, csv_block, csv_columns
from pm_dhj.study.executors import design_executor

if TYPE_CHECKING:  # annotations only
    from distributed import Client

    from pm_dhj.study.grid import Grid

LIGHT = ("status", "cond_G", "cond_Jdh", "cond_fro_Jdh", "lci", "lti", "singularity")
"""The columns a chunk sends back: what ``summary.json`` and the maps read."""
TEXT = ("status", "singularity")
STORE_NAME = ".pm_dhj-chunks"
"""The folder inside ``out`` holding the manifest, the chunks' columns and the CSV parts."""
MANIFEST_NAME = "manifest.json"
CHUNK_POSES = 4096
"""Poses a chunk holds by default (whole rows: at least one row)."""
FORMATS = ("csv", "parquet")
MIN_CHUNKS = 8
"""A grid is cut into at least this many chunks (if it has the rows): work to share, progress
to show, something finished to keep on Ctrl-C."""
CHUNK_FILE = re.compile(r"(part-[a-z]+|light)-\d{8}-[\w-]+\.(csv|parquet|npz)")
"""The names of the files chunks are written to (a random part: :func:`tempfile.mkstemp`)."""


@dataclass(frozen=True)
class ChunkJob:
    """What a worker needs for one chunk: the engine recipe, units, ``(selection, limits)``,
    the chunk's rows (``[(index, poses SI)]``), its number, where to write and how."""

    spec: object
    units: tuple[str, ...]
    task: tuple[str, bool]
    rows: list
    chunk: int
    store: str
    dataset: str
    format: str
    driven: tuple[int, ...]
    shape: tuple[int, int, int]
    """``(n_act, n_points, dof)`` of the engine: the columns' widths."""
    evaluate: Callable[..., list]
    """The sweep's row evaluation (:class:`Plan`)."""
    block: int
    grid: Optional[dict] = None
    """The grid's coordinates and axes (:func:`~pm_dhj.io.parquet.grid_metadata`)."""


@dataclass
class ChunkOutcome:
    """A finished chunk: its files per unit, the file of its columns, the columns."""

    chunk: int
    parts: dict[str, str]
    light_file: str
    light: dict[str, dict[str, NDArray[np.generic]]]
    problems: dict[str, dict[int, str]] = field(default_factory=dict)


def chunk_rows(grid: Grid, first: int, stop: int) -> list:
    """Rows ``first`` to ``stop`` of ``grid`` as :meth:`Grid.rows` gives them (serpentine order,
    the same poses), built for those rows only (a chunk never needs the whole grid)."""
    outer = np.unravel_index(np.arange(first, stop), grid.shape[:3])
    n = stop - first
    poses = np.zeros((n, grid.shape[3], 6))
    for k, coord in enumerate(grid.coords):
        c = POSE_COORDS.index(coord)
        poses[:, :, c] = grid.axis(3)[None, :] if k == 3 else grid.axis(k)[outer[k]][:, None]
    out = []
    for j in range(n):
        k = first + j
        index = (int(outer[0][j]), int(outer[1][j]), int(outer[2][j]), k % 2 == 1)
        out.append((index, poses[j][::-1] if k % 2 else poses[j]))
    return out


def _arrays(n, units, n_act, n_points, dof):
    """NaN columns of ``n`` poses (the sweep's :func:`~pm_dhj.study.sweep._empty`, flat)."""

    def nan(*tail):
        return np.full((n,) + tail, np.nan)

    return {
        unit: {
            "status": np.full(n, Status.SKIPPED, dtype=object),
            "pose": nan(6),
            "q": nan(n_act),
            "sv_Jdh": nan(dof),
            "GT": nan(n_act + 6 - dof, 6),
            "points": nan(n_points, 3),
            "iti": nan(n_act),
            "oti": nan(n_act),
            "singularity": np.full(n, "", dtype=object),
            **{k: nan() for k in ("cond_G", "cond_Jdh", "cond_fro_Jdh", "lci", "manipulability")},
            "lti": nan(),
        }
        for unit in units
    }


def run_chunk(job: ChunkJob) -> ChunkOutcome:
    """Evaluate a chunk's rows (``job.block`` at a time, as a sweep in one process does: the
    same numbers), write its file per unit and its columns; return them."""

    n_ry = len(job.rows[0][1])
    n = len(job.rows) * n_ry
    data = _arrays(n, job.units, *job.shape)
    problems: dict[str, dict[int, str]] = {unit: {} for unit in job.units}
    position = {index[:3]: j for j, (index, _) in enumerate(job.rows)}
    for start in range(0, len(job.rows), job.block):
        block = job.rows[start : start + job.block]
        for index, unit, row in job.evaluate(job.spec, job.units, job.task, block):
            at, reverse = position[index[:3]] * n_ry, index[3]
            order = slice(None, None, -1) if reverse else slice(None)
            for name, value in row.items():
                if name != "problems":
                    data[unit][name][at : at + n_ry] = np.asarray(value)[order]
            for j, msg in enumerate(row.get("problems", ())):
                if msg:
                    problems[unit][at + (n_ry - 1 - j if reverse else j)] = msg
    asked = np.concatenate([poses[::-1] if index[3] else poses for index, poses in job.rows])
    parts = {}
    for unit in job.units:
        text = np.full(n, "", dtype=object)
        for k, msg in problems[unit].items():
            text[k] = msg
        if job.format == "parquet":
            table = parquet_table(unit, asked, data[unit], text, job.driven, job.grid)
            parts[unit] = write_part(table, Path(job.dataset), unit, job.chunk)
        else:
            parts[unit] = _write_bytes(
                job.store,
                f"part-{unit}-{job.chunk:08d}-",
                ".csv",
                csv_block(unit, asked, data[unit], text, job.driven),
            )
    light = {u: {k: data[u][k] for k in LIGHT} for u in job.units}
    light_file = _write_light(job.store, job.chunk, light, problems)
    return ChunkOutcome(job.chunk, parts, light_file, light, problems)


def _write_bytes(folder: str, prefix: str, suffix: str, payload: bytes) -> str:
    """``payload`` in a new file of random name in ``folder`` (``O_EXCL``: never a link)."""
    fd, path = tempfile.mkstemp(prefix=prefix, suffix=suffix, dir=folder)
    with os.fdopen(fd, "wb") as fh:
        fh.write(payload)
    return os.path.basename(path)


def _write_light(folder, chunk, light, problems):
    """The chunk's :data:`LIGHT` columns (and problems) as ``.npz``: what a resumed run reads."""
    arrays = {}
    for unit, columns in light.items():
        for name, value in columns.items():
            arrays[f"{unit}/{name}"] = value.astype(str) if name in TEXT else value
        found = problems[unit]
        arrays[f"{unit}/problem_at"] = np.array(sorted(found), dtype=np.int64)
        arrays[f"{unit}/problem"] = np.array([found[k] for k in sorted(found)], dtype=str)
    fd, path = tempfile.mkstemp(prefix=f"light-{chunk:08d}-", suffix=".npz", dir=folder)
    with os.fdopen(fd, "wb") as fh:
        np.savez(fh, **arrays)
    return os.path.basename(path)


def _read_light(folder, name, units):
    with np.load(Path(folder) / name, allow_pickle=False) as z:
        light = {
            u: {k: z[f"{u}/{k}"].astype(object) if k in TEXT else z[f"{u}/{k}"] for k in LIGHT}
            for u in units
        }
        problems = {
            u: dict(zip(z[f"{u}/problem_at"].tolist(), z[f"{u}/problem"].tolist())) for u in units
        }
    return light, problems


def fingerprint(
    spec: object, files: tuple, grid: Grid, units: tuple, task: tuple, chunk: int, fmt: str
) -> str:
    """SHA-256 of what a sweep's numbers depend on: the engine's recipe (and the content of the
    files it reads), the grid's axes, units, selection and limits, the chunking and format."""
    digest = hashlib.sha256()
    for part in (
        pickle.dumps(spec),
        pickle.dumps(files),
        *(np.ascontiguousarray(a, float).tobytes() for a in grid.axes),
        pickle.dumps((grid.coords, tuple(units), tuple(task), int(chunk), fmt)),
    ):
        digest.update(hashlib.sha256(part).digest())
    return digest.hexdigest()


def _regular(path: Path) -> bool:
    try:
        return stat.S_ISREG(os.lstat(path).st_mode)
    except OSError:
        return False


def _own_folder(path: Path, param: str) -> Path:
    """``path`` as a real folder (made if missing); a link or a file there is refused."""
    if path.is_symlink() or (path.exists() and not path.is_dir()):
        raise InputError(
            f"out=: {path} is a link or a file, not a folder pm_dhj made; move it away",
            param=param,
        )
    path.mkdir(exist_ok=True)
    return path


class ChunkStore:
    """The chunks of one sweep in ``out``: the manifest, the chunks' files, their columns."""

    def __init__(self, out: Path, fmt: str, key: str, resume: bool) -> None:
        if fmt not in FORMATS:
            raise InputError(f"format={fmt!r}: give one of {', '.join(FORMATS)}", param="format")
        self.out, self.format, self.key = _own_folder(Path(out), "out"), fmt, key
        self.folder = _own_folder(self.out / STORE_NAME, "out")
        self.dataset = (
            _own_folder(self.out / PARQUET_NAME, "out") if fmt == "parquet" else self.folder
        )
        old = self._manifest()
        if resume and old.get("fingerprint") not in (None, key):
            raise InputError(
                f"resume=: the chunks in {self.out} are of another sweep (model, grid, "
                "units, selection, limits, chunk size or format differ); run without resume",
                param="resume",
            )
        self.chunks: dict[int, dict] = {}
        kept = old.get("chunks", {}) if resume else {}
        for key_text, entry in kept.items():
            files = [self.folder / entry["light"]] + [
                self.dataset / name for name in entry["parts"].values()
            ]
            if all(_plain(f.name) and _regular(f) for f in files):
                self.chunks[int(key_text)] = entry
        self._remove_unlisted()
        self._save()

    def _manifest(self) -> dict:
        path = self.folder / MANIFEST_NAME
        if not _regular(path):
            return {}
        try:
            found = json.loads(path.read_text())
        except (OSError, ValueError):
            return {}
        return found if isinstance(found, dict) and isinstance(found.get("chunks"), dict) else {}

    def _remove_unlisted(self) -> None:
        """Remove the chunk files this run does not keep: those the old manifest lists, and
        files named as a chunk's (``part-*``, ``light-*``) that no manifest lists (a worker's,
        finished after an interruption): regular files only, never a link or a folder."""
        keep = {e["light"] for e in self.chunks.values()}
        keep |= {n for e in self.chunks.values() for n in e["parts"].values()}
        for folder in {self.folder, self.dataset}:
            for path in folder.iterdir():
                name = path.name
                ours = CHUNK_FILE.fullmatch(name) is not None
                if ours and name not in keep and _regular(path):
                    path.unlink()

    def _save(self) -> None:
        manifest = {"fingerprint": self.key, "format": self.format, "chunks": self.chunks}
        atomic_write_text(self.folder / MANIFEST_NAME, json.dumps(manifest, indent=1) + "\n")

    def record(self, outcome: ChunkOutcome) -> None:
        """A finished chunk into the manifest (rewritten whole: an interruption keeps it)."""
        self.chunks[outcome.chunk] = {"parts": outcome.parts, "light": outcome.light_file}
        self._save()

    def light(self, chunk: int, units: tuple[str, ...]) -> tuple[dict, dict]:
        """The columns and problems of a chunk kept from an earlier run."""
        return _read_light(self.folder, self.chunks[chunk]["light"], units)

    def remove(self) -> None:
        """Remove the store folder (the CSV parts, the columns, the manifest)."""
        shutil.rmtree(self.folder, ignore_errors=True)


def _plain(name: object) -> bool:
    return (
        isinstance(name, str)
        and bool(name)
        and name == os.path.basename(name)
        and name not in (".", "..")
    )


@dataclass
class ChunkedTables:
    """The tables a chunked sweep wrote (``result.written``): installed by the report."""

    store: ChunkStore
    units: tuple[str, ...]
    n_chunks: int
    header: list[str]
    skipped: Callable[[int, str], bytes]
    """``(chunk, unit) -> bytes``: the CSV rows of a chunk not computed (``skipped``)."""

    def install(self, folder: Path) -> list[str]:
        """``sweep.csv`` merged into ``folder`` (the parts in order; a chunk not computed as
        ``skipped`` rows), or the Parquet dataset left where it is; the names to list."""
        if self.store.format == "parquet":
            return [PARQUET_NAME]
        with open(folder / CSV_NAME, "x", newline="") as fh:
            csv.writer(fh).writerow(self.header)
            fh.flush()
            for unit in self.units:
                for chunk in range(self.n_chunks):
                    entry = self.store.chunks.get(chunk)
                    if entry is None:
                        fh.buffer.write(self.skipped(chunk, unit))
                        continue
                    with open(self.store.folder / entry["parts"][unit], "rb") as part:
                        shutil.copyfileobj(part, fh.buffer)
            fh.buffer.flush()
        if len(self.store.chunks) == self.n_chunks:
            self.store.remove()  # complete: the parts are merged
        return [CSV_NAME]


class Sweeping(Protocol):
    """The sweep result a chunked sweep fills (:class:`~pm_dhj.study.sweep.SweepResult`)."""

    grid: Grid
    units: tuple
    data: dict
    problems: dict
    interrupted: str


@dataclass(frozen=True)
class Plan:
    """How a chunked sweep runs: where it writes, in which format, with what chunks, and the
    sweep's row evaluation (``evaluate(spec, units, task, rows)``: picklable, run by workers,
    ``block`` rows at a time; ``files``: fingerprints of the files the engine reads)."""

    out: Path
    format: str
    resume: bool
    chunk_size: Optional[int]
    shape: tuple[int, int, int]
    progress: bool
    evaluate: Callable[..., list]
    block: int
    files: tuple


def chunked_sweep(
    result: Sweeping,
    spec: object,
    task: tuple[str, bool],
    where: tuple[int, Optional[str], Optional[Client]],
    plan: Plan,
) -> ChunkedTables:
    """:func:`run_chunks` on the executor of ``where = (jobs, dask, client)``
    (:func:`~pm_dhj.study.executors.design_executor`, the optimizer's)."""
    jobs, dask, client = where
    return run_chunks(result, spec, task, plan, design_executor(jobs, dask, client=client))


def run_chunks(
    result: Sweeping,
    spec: object,
    task: tuple[str, bool],
    plan: Plan,
    executor: ContextManager[tuple[Executor, int]],
) -> ChunkedTables:
    """Compute the chunks of ``result.grid`` not yet in ``plan.out`` on the executor that
    ``executor`` opens, with its number of workers (at most ``2 * workers + 1`` chunks in
    flight: the client holds only those), write the columns each sends into ``result.data``
    as it arrives, record it in the manifest. A Ctrl-C or SIGTERM, also while the workers
    start or end, keeps the chunks finished (``result.interrupted``)."""
    out, fmt, resume, shape = plan.out, plan.format, plan.resume, plan.shape
    chunk_size, progress = plan.chunk_size, plan.progress
    grid, units = result.grid, tuple(result.units)
    n_rows = int(np.prod(grid.shape[:3]))
    per = max(1, int(chunk_size or CHUNK_POSES) // max(grid.shape[3], 1))
    per = min(per, -(-n_rows // MIN_CHUNKS))  # a small grid: still several chunks
    if per > plan.block:  # whole blocks of rows: the batches a sweep in one process solves
        per -= per % plan.block
    bounds = list(range(0, n_rows, per)) + [n_rows]
    key = fingerprint(spec, plan.files, grid, units, task, per, fmt)
    store = ChunkStore(out, fmt, key, resume)
    driven = tuple(k for k in range(6) if POSE_COORDS[k] in grid.coords)
    n_ry = grid.shape[3]
    flat = {u: {k: result.data[u][k].reshape(-1) for k in LIGHT} for u in units}

    def put(chunk, light, problems):
        at = bounds[chunk] * n_ry
        for unit in units:
            for name in LIGHT:
                values = light[unit][name]
                flat[unit][name][at : at + len(values)] = values
            for k, msg in problems[unit].items():
                index = np.unravel_index(at + int(k), grid.shape)
                result.problems[unit][tuple(int(i) for i in index)] = msg

    for chunk in store.chunks:
        put(chunk, *store.light(chunk, units))
    pending = [c for c in range(len(bounds) - 1) if c not in store.chunks]

    meta = grid_metadata(grid.coords, grid.axes) if fmt == "parquet" else None

    def job(chunk):
        rows = chunk_rows(grid, bounds[chunk], bounds[chunk + 1])
        return ChunkJob(
            spec,
            units,
            task,
            rows,
            chunk,
            str(store.folder),
            str(store.dataset),
            fmt,
            driven,
            shape,
            plan.evaluate,
            plan.block,
            meta,
        )

    rows_of = {c: (bounds[c + 1] - bounds[c]) * len(units) for c in pending}
    bar = progress_bar(  # in rows (of each unit), as a sweep in one process counts
        total=sum(rows_of.values()), unit="row", desc="sweep", disable=not progress, leave=False
    )

    def done(outcome):
        put(outcome.chunk, outcome.light, outcome.problems)
        store.record(outcome)
        bar.update(rows_of[outcome.chunk])

    running: set[Future] = set()
    try:
        with executor as (pool, workers):
            window = 2 * max(1, workers) + 1
            for chunk in pending:
                running.add(pool.submit(run_chunk, job(chunk)))
                running = _drain(running, done, len(running) >= window)
            while running:
                running = _drain(running, done, True)
    except KeyboardInterrupt as exc:
        for future in running:
            future.cancel()
        _drain(running, done, False, errors=False)  # keep what finished
        result.interrupted = "SIGTERM" if isinstance(exc, Terminated) else "SIGINT"
    finally:
        bar.close()
    header = csv_columns(shape[0], shape[2])

    def skipped(chunk: int, unit: str) -> bytes:
        rows = chunk_rows(grid, bounds[chunk], bounds[chunk + 1])
        asked = np.concatenate([p[::-1] if i[3] else p for i, p in rows])
        data = _arrays(len(asked), units, *shape)[unit]
        return csv_block(unit, asked, data, np.full(len(asked), "", dtype=object), driven)

    return ChunkedTables(store, units, len(bounds) - 1, header, skipped)


def _drain(running, take, block, errors=True):
    """Take in the chunks done (with ``block``, at least one: the first to complete); the rest
    keep running. ``errors=False``: a chunk that failed or was cancelled is left out."""
    done, rest = wait(running, timeout=None if block else 0, return_when=FIRST_COMPLETED)
    for future in done:
        if not errors and (future.cancelled() or future.exception() is not None):
            continue
        take(future.result())
    return rest
