"""Study stage, workspace sweep: every pose of a grid, in every length unit, through the pipeline.

The grid is walked row by row (one row = all ``ry`` at fixed ``y, z, rx``), rows in
serpentine order so that each pose warm-starts the loop closure of the next. Rows are the
unit of work for parallel jobs, progress and partial results: a Ctrl-C keeps every finished
row. One bad pose never stops a sweep; it is marked ``unreachable`` or ``singular``.
"""

from __future__ import annotations

import hashlib
import os
import pickle
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Mapping, Optional, Sequence, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pm_dhj.core.conventions import POSE_COORDS, scale_poses
from pm_dhj.core.errors import InputError
from pm_dhj.core.processes import Terminated, deferred_signals, worker_pool
from pm_dhj.core.progress import progress_bar
from pm_dhj.core.statuses import Status
from pm_dhj.core.units import length_scale, parse_units
from pm_dhj.core.validate import MAX_POSES, check_count, check_pose_magnitudes
from pm_dhj.dhj.api import evaluate_checked
from pm_dhj.dhj.pipeline import require_task, selection_of
from pm_dhj.dhj.selection import check_selection
from pm_dhj.engines.protocol import Engine, Poses
from pm_dhj.io.atomic import check_output_folder
from pm_dhj.io.parquet import write_parquet
from pm_dhj.io.tables import write_csv
from pm_dhj.model.registry import make_engine, with_legacy
from pm_dhj.study.chunks import LIGHT, ChunkedTables, Plan, chunked_sweep
from pm_dhj.study.grid import Grid, as_grid, default_grid
from pm_dhj.study.memory import _gib, memory_estimate
from pm_dhj.study.selection_study import study

if TYPE_CHECKING:  # annotations only
    from distributed import Client

    from pm_dhj.core.annotations import PathLike


STATUS_SKIPPED = Status.SKIPPED
ROW_BLOCK = 32
"""Rows evaluated as one batch in this process (the unit of progress and of what a Ctrl-C
keeps); the URDF engine solves them side by side."""
STATUS_ERROR = Status.ERROR

__all__ = ["Grid", "SweepResult", "as_grid", "engine_recipe", "sweep"]


class OwnEngine:
    """``unit -> Engine`` for an engine object a caller passed: the object itself, as it is
    (with any change the caller made to it), in its own unit; other units (and worker
    processes, which get :attr:`rebuild`) rebuild it from its recipe."""

    def __init__(self, engine: Engine) -> None:
        self.engine, self.rebuild = engine, engine.recipe()

    def __call__(self, unit):
        return self.engine if unit == self.engine.length_unit else _engine(self.rebuild, unit)


def engine_recipe(
    model: object = None,
    engine: str = "generic",
    xacro_args: Optional[Mapping[str, object]] = None,
    task: object = None,
    *,
    design: Optional[Mapping[str, object]] = None,
    **geometry: object,
) -> Union[partial, OwnEngine]:
    """``unit -> Engine`` for a model given as an engine (loaded URDF, closed form in any
    unit: :class:`OwnEngine`), a URDF path or a bundled name with its ``design``
    (:func:`~pm_dhj.model.registry.make_engine`; picklable: worker processes rebuild engines
    from it)."""
    if isinstance(model, Engine):
        if design or any(v is not None for v in geometry.values()):
            raise InputError(
                "design=: the model is an engine already built; give a bundled mechanism's "
                "name as model= to set its design",
                param=("design", "model"),
            )
        return OwnEngine(model)
    return partial(
        make_engine,
        engine,
        model=None if model is None else str(model),
        xacro_args=xacro_args,
        task=None if task is None else str(task),
        design=with_legacy(design, geometry),
    )


def _row_result(engine, poses_si, unit, task, segments=None):
    """One batch of poses; ``task`` = (selection spec, enforce joint limits)."""
    selection, limits = task
    poses = Poses(scale_poses(poses_si, length_scale(unit)))
    ev = evaluate_checked(engine, poses, selection, limits=limits, segments=segments)
    return {
        "status": ev.status,
        "problems": ev.problems,
        "pose": ev.state.pose,
        "q": ev.state.q,
        "cond_G": ev.cond_G,
        "cond_Jdh": ev.cond_Jdh,
        "cond_fro_Jdh": ev.cond_fro_Jdh,
        "lci": ev.lci_Jdh,  # the sweep table's columns keep their names (CSV contract)
        "manipulability": ev.manipulability_Jdh,
        "sv_Jdh": ev.singular_values_Jdh,
        "GT": ev.GT,
        "points": ev.state.points,
        **_transmission_columns(ev, engine.n_actuated),
    }


def _transmission_columns(ev, n_act):
    """``iti``/``oti`` (N, n_a), ``lti`` (N,) and ``singularity`` (N,) of an evaluation; NaN
    and ``"unknown"`` where the engine has no actuation geometry."""
    tr, n = ev.transmission, len(ev.status)
    if tr is None:
        return {
            "iti": np.full((n, n_act), np.nan),
            "oti": np.full((n, n_act), np.nan),
            "lti": np.full(n, np.nan),
            "singularity": np.full(n, "unknown", dtype=object),
        }
    return {"iti": tr.iti, "oti": tr.oti, "lti": tr.lti, "singularity": tr.singularity}


_WORKER: dict = {}


def _engine(recipe, unit):
    """The engine of ``recipe`` in ``unit``, built once per process and per content of the
    files it reads (an edited model file is loaded again)."""
    if isinstance(recipe, OwnEngine):
        return recipe(unit)
    key = pickle.dumps((recipe, unit, _fingerprints(recipe)))
    if key not in _WORKER:
        _WORKER[key] = recipe(unit)
    return _WORKER[key]


def _fingerprints(recipe):
    """SHA-256 of every existing file a recipe names (its arguments and keywords)."""
    values = list(getattr(recipe, "args", ())) + list(getattr(recipe, "keywords", {}).values())
    out = []
    for value in values:
        if isinstance(value, (str, os.PathLike)) and os.path.isfile(value):
            with open(value, "rb") as fh:
                out.append(hashlib.sha256(fh.read()).hexdigest())
    return tuple(out)


def _worker_rows(spec, units, selection, rows):
    """Evaluate consecutive rows (engines cached per process).

    All the rows go to the engine as one batch. An engine that closes loops numerically gets
    them as segments: each row (cut into pieces of at most ``SEGMENT`` poses) is solved by
    continuation from its own seeds, side by side with the others, so a row's result depends on
    that row alone and any split of the rows among processes gives the same numbers. A batch
    that fails unexpectedly is retried row by row.
    """
    out: list = []
    for unit in units:
        engine = _engine(spec, unit)
        segments = [len(poses) for _, poses in rows] if engine.continuation else None
        try:
            batch = _row_result(
                engine, np.concatenate([p for _, p in rows]), unit, selection, segments
            )
        except (KeyboardInterrupt, SystemExit):
            raise
        except Exception:  # one bad row must not mark the block: retry row by row
            out.extend(
                (index, unit, _guarded_row(engine, poses, unit, selection)) for index, poses in rows
            )
            continue
        out.extend(
            (index, unit, _slice_rows(batch, k, len(poses)))
            for k, (index, poses) in enumerate(rows)
        )
    return out


def _guarded_row(engine, poses, unit, selection):
    """One row; an unexpected failure marks the row's poses ``error`` instead of ending the
    sweep."""
    try:
        return _row_result(engine, poses, unit, selection)
    except (KeyboardInterrupt, SystemExit):
        raise
    except Exception as exc:  # a sweep never dies on one bad row: it is marked and reported
        msg = f"{type(exc).__name__}: {exc}"
        return {
            "status": np.full(len(poses), STATUS_ERROR, dtype=object),
            "problems": [msg] * len(poses),
            "singularity": np.full(len(poses), "unknown", dtype=object),
        }


def _slice_rows(batch, k, n):
    return {name: value[k * n : (k + 1) * n] for name, value in batch.items()}


@dataclass
class SweepResult:
    """Arrays over the grid, per unit: ``data[unit][name]`` has shape ``grid.shape + (...)``.

    Angles in rad; lengths in that unit. ``status`` is ``ok``, ``unreachable``, ``singular``,
    ``invalid-selection``, ``error`` (an unexpected failure in that row, message in
    ``problems``) or ``skipped`` (not computed: the sweep was interrupted). ``interrupted``
    is ``""``, or the signal that stopped the sweep (``"SIGINT"``, ``"SIGTERM"``).
    """

    grid: Grid
    units: tuple
    selection: str
    engine: str
    model: str
    motion: str
    n_actuated: int
    data: dict
    problems: dict
    interrupted: str = ""
    selection_study: Optional[list] = None
    written: Optional[ChunkedTables] = None
    """A chunked sweep (``out=``): its tables, already written; ``data`` then holds only the
    columns the summary and maps read (:data:`~pm_dhj.study.chunks.LIGHT`)."""

    def to_csv(self, path: Path) -> None:
        """Write ``sweep.csv`` (columns in the README) to ``path``."""
        self._whole("to_csv")
        write_csv(self, path)

    def to_parquet(self, folder: Path) -> list[str]:
        """Write the table as a Parquet dataset (a new folder; :mod:`pm_dhj.io.parquet`)."""
        self._whole("to_parquet")
        return write_parquet(self, folder)

    def _whole(self, what: str) -> None:
        if self.written is not None:
            raise InputError(
                f"{what}: this sweep wrote its table as it ran (out=); read it from there",
                param="out",
            )

    def valid(self, unit: str) -> NDArray[np.bool_]:
        return self.data[unit]["status"] == "ok"


def model_grid(engine: Engine) -> Grid:
    """The default :func:`~pm_dhj.study.grid.default_grid` of ``engine`` (SI)."""
    return default_grid(engine)


def _empty(grid, units, n_act, n_points, dof=None, only=None):
    """NaN arrays over the grid; ``dof`` (default ``n_act``) freedoms: ``J_dh`` has ``dof``
    singular values and ``G^T`` ``n_act + 6 - dof`` rows (redundant actuation: more).
    ``only``: those columns alone (a chunked sweep's: the summary's)."""
    dof = n_act if dof is None else dof
    tails = {"pose": (6,), "q": (n_act,), "sv_Jdh": (dof,), "GT": (n_act + 6 - dof, 6)}
    tails.update({"points": (n_points, 3), "iti": (n_act,), "oti": (n_act,)})
    scalars = ("cond_G", "cond_Jdh", "cond_fro_Jdh", "lci", "manipulability", "lti")
    texts = {"status": STATUS_SKIPPED, "singularity": ""}
    names = only or ["status", *tails, "singularity", *scalars]

    def column(name):
        if name in texts:
            return np.full(grid.shape, texts[name], dtype=object)
        return np.full(grid.shape + tails.get(name, ()), np.nan)

    data = {unit: {name: column(name) for name in names} for unit in units}
    return data, {unit: {} for unit in units}


def _store(data, problems, index, unit, row):
    """Put one finished row into the arrays, whole: every value is prepared first, then
    written while SIGINT and SIGTERM are held (raised once the row is in), so that an
    interruption never leaves a row half-written (``ok`` with no transmission indices)."""
    iy, iz, irx, reverse = index
    order = slice(None, None, -1) if reverse else slice(None)
    values = {name: np.asarray(v)[order] for name, v in row.items() if name != "problems"}
    messages = row.get("problems", ())
    n = len(messages)
    found = {
        (iy, iz, irx, n - 1 - j if reverse else j): msg for j, msg in enumerate(messages) if msg
    }
    with deferred_signals():
        for name, value in values.items():
            data[unit][name][iy, iz, irx] = value
        problems[unit].update(found)


def sweep(
    model: object = None,
    grid: Union[Grid, Mapping[str, ArrayLike], None] = None,
    units: Sequence[str] = ("m", "mm"),
    selection: Optional[str] = None,
    engine: str = "generic",
    jobs: int = 1,
    progress: bool = True,
    study_selections: bool = False,
    *,
    design: Optional[Mapping[str, object]] = None,
    xacro_args: Optional[Mapping[str, object]] = None,
    limits: bool = True,
    task: object = None,
    study_after: bool = False,
    out: Optional[PathLike] = None,
    format: str = "csv",
    client: Optional[Client] = None,
    dask: Optional[str] = None,
    resume: bool = False,
    chunk_size: Optional[int] = None,
    **legacy: object,
) -> SweepResult:
    """Sweep ``grid`` (default: the model's :func:`~pm_dhj.study.grid.default_grid`; the
    2PUS-2PRS's is the paper's Table 1) with the model in each of ``units``.

    Parameters
    ----------
    model : str, Path or Engine, optional
        Closed-loop URDF, bundled mechanism name (default: the 2PUS-2PRS), or an engine: a model
        from :func:`pm_dhj.load` (re-loaded in each unit from its file) or a closed-form model
        (converted to each unit); with a name or path ``engine`` picks the kind.
    grid : Grid or dict, optional
        Default: :func:`~pm_dhj.study.grid.default_grid` of the model (a grid of its own
        motion; the paper's Table 1 for the TyTzRxRy family); a dict gives some of that grid's
        axes by coordinate, in SI.
    design : mapping, optional
        Design parameters of a bundled mechanism, name -> SI value (``{"l2": 0.48}``; the names
        ``pm-dhj info NAME`` lists): its closed form built with them, or (generic engine) the
        URDF generated with them. The old keywords ``ra=``, ``rb=``, ``l=``, ``h=`` say the same.
    units : tuple of "m" / "mm", or a text such as "m,mm"
    xacro_args : dict, optional
        With a ``.xacro`` model: its ``<xacro:arg>`` values (name -> value).
    limits : bool
        Poses outside the joint limits or cones get the status ``limit`` (default True).
    task : str or Path, optional
        A task file completing the model file (README "Task keys").
    selection : str, optional
        Extended selection spec; default the model's declared one.
    jobs : int
        Worker processes (rows are shared out); 1 runs in this process.
    study_selections : bool
        Also evaluate ``cond(J_dh)`` of every valid square selection (``--selection all``).
    out : str or Path, optional
        A chunked sweep (:mod:`pm_dhj.study.chunks`): chunks computed and written where they
        run (``jobs`` processes, a Dask cluster), the table streamed into ``out``; the result
        holds the summary's columns only (``written``: the tables).
    format, client, dask, resume, chunk_size
        With ``out``: ``"csv"`` or ``"parquet"`` (``sweep.parquet/``); a Dask client (left
        open) or ``dask=`` ``"local:N"``/an address; keep an earlier run's chunks of the same
        sweep; poses a chunk holds (whole rows, default 4096).
    study_after : bool
        The caller runs :func:`add_selection_study` on the result afterwards (the CLI does, once
        the sweep's files are written): its memory counts in the check below.

    Raises
    ------
    InputError
        Before anything is computed, where the result arrays (and the selection study's, with
        ``study_selections`` or ``study_after``) would need more than :data:`MEMORY_SHARE` of
        the memory available (:func:`check_memory`: the message gives the estimate).

    Returns
    -------
    SweepResult
        On Ctrl-C the rows finished so far are kept (``interrupted=True``) and the exception
        is not propagated; callers decide what to do.
    """
    units = parse_units(units)
    spec = engine_recipe(model, engine, xacro_args, task, design=design, **_legacy(legacy))
    chosen = with_legacy(design, legacy)
    probe = require_task(_engine(spec, units[0]))
    grid = as_grid(grid, model_grid(probe))
    selection = str(selection_of(probe, selection))  # a SelectionSpec as its text
    chunked = out is not None
    if not chunked and (format != "csv" or client or dask or resume or chunk_size):
        raise InputError(
            "format=, client=, dask=, resume=, chunk_size=: a chunked sweep writes its table "
            "as it runs: give out= too",
            param=("out", "format", "resume"),
        )
    _check_inputs(probe, grid, units, selection, study_selections or study_after, chunked)
    jobs = _check_jobs(jobs, grid.size // max(len(grid.axis(3)), 1))
    shape = (probe.n_actuated, len(probe.point_names), probe.motion.dof)
    data, problems = _empty(grid, units, *shape, only=LIGHT if chunked else None)
    result = SweepResult(
        grid,
        tuple(units),
        selection,
        probe.kind,
        _shown_model(probe, model, chosen),
        probe.motion.name,
        probe.n_actuated,
        data,
        problems,
    )
    if out is not None:
        run_spec: object = spec
        if isinstance(spec, OwnEngine) and (jobs > 1 or dask or client):
            run_spec = spec.rebuild  # workers rebuild the caller's object
        options = (format, resume, chunk_size, shape, progress, _worker_rows, ROW_BLOCK)
        plan = Plan(Path(check_output_folder(out)), *options, _fingerprints(run_spec))
        for unit in units:  # built once here: forked workers inherit them
            _engine(run_spec, unit)
        where = (jobs, dask, client)
        result.written = chunked_sweep(result, run_spec, (selection, limits), where, plan)
        return result
    rows = list(grid.rows())
    bar = progress_bar(
        total=len(rows) * len(units), unit="row", desc="sweep", disable=not progress, leave=False
    )
    try:
        for index, unit, row in _run_rows(spec, units, (selection, limits), rows, jobs):
            _store(data, problems, index, unit, row)
            bar.update(1)
    except KeyboardInterrupt as exc:
        result.interrupted = "SIGTERM" if isinstance(exc, Terminated) else "SIGINT"
    finally:
        bar.close()
    if study_selections and not result.interrupted:
        add_selection_study(result, progress)
    return result


LEGACY_DESIGN = ("ra", "rb", "l", "h")
"""The old geometry keywords of :func:`sweep` (the 2PUS-2PRS family's names): ``design=``."""


def _legacy(given: Mapping[str, object]) -> dict[str, object]:
    """The old keywords ``ra, rb, l, h`` (as ``design=`` says them); any other is a TypeError,
    as Python raises for an unknown keyword."""
    unknown = sorted(set(given) - set(LEGACY_DESIGN))
    if unknown:
        raise TypeError(f"sweep() got an unexpected keyword argument {unknown[0]!r}")
    return dict(given)


def _shown_model(probe, model, design):
    """The model as the result names it: the engine's source, or a bundled mechanism with its
    design (``delta with l2=0.48``) where one is set."""
    if not design:
        return probe.source
    shown = ", ".join(f"{k}={v}" for k, v in design.items())
    return f"{model or '2pus-2prs'} with {shown}"


def add_selection_study(result: SweepResult, progress: bool = True) -> SweepResult:
    """Fill ``result.selection_study`` (``--selection all``): ``cond(J_dh)`` of every valid
    square selection over the swept poses. A Ctrl-C (or SIGTERM) during it leaves the sweep's
    numbers as they are, sets ``result.interrupted`` and returns ``result``."""
    try:
        result.selection_study = study(result, progress)
    except KeyboardInterrupt as exc:
        result.interrupted = "SIGTERM" if isinstance(exc, Terminated) else "SIGINT"
    return result


def _check_inputs(probe, grid, units, selection, with_study=False, chunked=False):
    """Refuse at once what would fail pose by pose: a selection of the wrong shape, a grid too
    large for memory, poses far outside the model."""
    check_selection(selection, len(probe.point_names), probe.motion)
    check_count(grid.size, MAX_CHUNKED_POSES if chunked else MAX_POSES, "grid poses")
    check_memory(probe, grid.size, len(units), with_study, chunked)
    extremes = np.zeros((1, 6))  # the largest magnitude of each coordinate: its axis's
    for coord, values in zip(grid.coords, grid.axes):
        extremes[0, POSE_COORDS.index(coord)] = np.abs(values).max()
    check_pose_magnitudes(scale_poses(extremes, length_scale(units[0])), probe.size, units[0])


MAX_CHUNKED_POSES = 100_000_000
"""Most poses per unit of a chunked sweep (``out=``): its result holds the summary's columns."""
MEMORY_SHARE = 0.8
"""Share of the memory available when a sweep starts that it may plan to hold."""


def available_memory() -> Optional[int]:
    """Bytes of memory available now (Linux ``MemAvailable``), None where unknown."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def check_memory(
    probe: Engine, n_poses: int, n_units: int, with_study: bool = False, chunked: bool = False
) -> dict:
    """Refuse (InputError) a sweep whose arrays (:func:`memory_estimate`) would take more than
    :data:`MEMORY_SHARE` of the memory available, before anything is allocated; the message
    gives the estimate and how to reduce it. Returns the estimate."""
    need = memory_estimate(probe, n_poses, n_units, with_study, chunked)
    available = available_memory()
    total = need["sweep"] + need["study"]
    if available is None or total <= MEMORY_SHARE * available:
        return need
    parts = f"{_gib(need['sweep'])} for the sweep's arrays"
    if with_study:
        parts += f", {_gib(need['study'])} for the selection study (selection='all')"
    raise InputError(
        f"the sweep's {n_poses:,} poses in {n_units} unit{'s' if n_units > 1 else ''} need "
        f"about {_gib(total)} of memory "
        f"({parts}), more than {MEMORY_SHARE:.0%} of the {_gib(available)} available; "
        "use a coarser grid (fewer values per axis), one unit"
        + (", or one selection instead of the study" if with_study else "")
        + f" (about {_gib(total / n_poses * 1000)} per 1,000 poses)",
        param=("grid", "units", "selection"),
    )


def _check_jobs(jobs, n_rows):
    """Worker processes: a whole number from 1 to 4 per core, at most one per grid row."""
    cores = os.cpu_count() or 1
    if (
        isinstance(jobs, bool)
        or not isinstance(jobs, (int, np.integer))
        or not 1 <= jobs <= 4 * cores
    ):
        raise InputError(
            f"jobs: {jobs!r}; give a whole number from 1 to {4 * cores} "
            f"(4 per core, {cores} cores here)"
        )
    return int(min(jobs, max(n_rows, 1)))


def _run_rows(spec, units, selection, rows, jobs):
    if jobs <= 1:
        block = ROW_BLOCK
        for start in range(0, len(rows), block):
            yield from _worker_rows(spec, units, selection, rows[start : start + block])
        return
    if isinstance(spec, OwnEngine):  # workers cannot share the caller's object: they rebuild it
        spec = spec.rebuild
    yield from _parallel_rows(spec, units, selection, rows, jobs)


def _parallel_rows(spec, units, selection, rows, jobs):
    """Rows shared among ``jobs`` worker processes, in chunks (the unit of work kept on Ctrl-C).

    Workers ignore SIGINT and die with this process (:func:`pm_dhj.core.processes.worker_init`);
    on Ctrl-C or SIGTERM here they are terminated and the finished chunks are kept.
    """
    n_chunks = min(len(rows), max(4 * jobs, len(rows) // ROW_BLOCK))
    bounds = np.linspace(0, len(rows), n_chunks + 1).astype(int)
    chunks = [(spec, units, selection, rows[a:b]) for a, b in zip(bounds[:-1], bounds[1:]) if b > a]
    with worker_pool(jobs) as pool:
        for out in pool.imap_unordered(_chunk_job, chunks):
            yield from out


def _chunk_job(args):
    return _worker_rows(*args)
