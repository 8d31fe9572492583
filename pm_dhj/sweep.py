"""Workspace sweep: every pose of a grid, in every length unit, through the whole pipeline.

The grid is walked row by row (one row = all ``ry`` at fixed ``y, z, rx``), rows in
serpentine order so that each pose warm-starts the loop closure of the next. Rows are the
unit of work for parallel jobs, progress and partial results: a Ctrl-C keeps every finished
row. One bad pose never stops a sweep; it is marked ``unreachable`` or ``singular``.
"""
import itertools
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field

import numpy as np
from tqdm import tqdm

from .engines import default_selection, make_engine
from .errors import InputError
from .pipeline import evaluate_state
from .units import length_scale

PAPER_RX = np.radians(np.linspace(-50, 50, 101))
PAPER_RY = np.radians(np.linspace(-50, 50, 101))
PAPER_Y = np.array([0.0])
PAPER_Z = np.linspace(0.100, 0.200, 3)
STATUS_SKIPPED = "skipped"
STATUS_ERROR = "error"


@dataclass(frozen=True)
class Grid:
    """Task-space grid in SI (m, rad); the paper's Table 1 workspace by default."""

    y: np.ndarray = field(default_factory=lambda: PAPER_Y.copy())
    z: np.ndarray = field(default_factory=lambda: PAPER_Z.copy())
    rx: np.ndarray = field(default_factory=lambda: PAPER_RX.copy())
    ry: np.ndarray = field(default_factory=lambda: PAPER_RY.copy())

    @property
    def shape(self):
        return (len(self.y), len(self.z), len(self.rx), len(self.ry))

    @property
    def size(self):
        return int(np.prod(self.shape))

    def rows(self):
        """``(index, poses)`` per row; ``index`` = (iy, iz, irx), poses (n_ry, 6) SI, serpentine."""
        for k, (iy, iz, irx) in enumerate(itertools.product(*(range(n) for n in self.shape[:3]))):
            ry = self.ry if k % 2 == 0 else self.ry[::-1]
            poses = np.zeros((len(ry), 6))
            poses[:, 1], poses[:, 2], poses[:, 3], poses[:, 4] = self.y[iy], self.z[iz], self.rx[irx], ry
            yield (iy, iz, irx, k % 2 == 1), poses


@dataclass(frozen=True)
class EngineSpec:
    """What a worker process needs to rebuild an engine (engines themselves are not pickled)."""

    kind: str
    model: str = None
    ra: float = None
    rb: float = None
    l: float = None
    h: float = None
    instance: object = None  # an analytic model in SI, used as given

    def build(self, unit):
        if self.instance is not None:
            return self.instance.scaled(length_scale(unit))
        return make_engine(self.kind, unit, self.model, self.ra, self.rb, self.l, self.h)

    @classmethod
    def of(cls, model, engine="generic", ra=None, rb=None, l=None, h=None):
        """From a URDF path, a bundled name, a loaded model, or an analytic model (in SI)."""
        from .analytic.base import AnalyticModel
        from .loader import ClosedLoopModel

        if isinstance(model, ClosedLoopModel):
            return cls("generic", str(model.path))
        if isinstance(model, AnalyticModel):
            return cls("analytic", instance=model)
        return cls(engine, None if model is None else str(model), ra, rb, l, h)


def as_grid(grid):
    """A :class:`Grid` from a Grid, None (the paper's workspace) or a mapping of SI arrays."""
    if grid is None or isinstance(grid, Grid):
        return grid or Grid()
    unknown = set(grid) - {"y", "z", "rx", "ry"}
    if unknown:
        raise InputError(f"grid: unknown axes {sorted(unknown)}; use y, z, rx, ry (SI: m, rad)")
    axes = {k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in grid.items()}
    for k, v in axes.items():
        if v.ndim != 1 or not v.size or not np.all(np.isfinite(v)):
            raise InputError(f"grid: axis {k!r} must be a non-empty 1-D array of finite values")
    return Grid(**axes)


def _row_result(engine, poses_si, unit, selection, warm):
    scale = length_scale(unit)
    poses = poses_si * np.r_[[scale] * 3, [1.0] * 3]
    state = engine.evaluate(poses, warm_start=warm.get(unit))
    if state.configurations is not None:
        ok = np.flatnonzero(state.reachable)
        warm[unit] = state.configurations[ok[-1]] if ok.size else None
    ev = evaluate_state(state, engine.n_actuated, engine.motion, selection)
    return {"status": ev.status, "problems": ev.problems, "pose": ev.state.pose, "q": ev.state.q,
            "cond_G": ev.cond_G, "cond_Jdh": ev.cond_Jdh, "cond_fro_Jdh": ev.cond_fro_Jdh, "lci": ev.lci,
            "manipulability": ev.manipulability, "sv_Jdh": ev.sv_Jdh, "GT": state.inverse_jacobian_t,
            "points": state.points}


_WORKER = {}


def _engine(spec, unit):
    key = (spec, unit)
    if key not in _WORKER:
        _WORKER[key] = spec.build(unit)
    return _WORKER[key]


def _worker_rows(spec, units, selection, rows, warm=None):
    """Evaluate consecutive rows (engines cached per process).

    Engines that close loops numerically go row by row, each row warm-starting the next;
    closed-form engines take all the rows as one batch.
    """
    warm = {} if warm is None else warm
    out = []
    for unit in units:
        engine = _engine(spec, unit)
        if not getattr(engine, "needs_warm_start", False) and len(rows) > 1:
            batch = _row_result(engine, np.concatenate([p for _, p in rows]), unit, selection, warm)
            out.extend((index, unit, _slice_rows(batch, k, len(poses)))
                       for k, (index, poses) in enumerate(rows))
            continue
        out.extend((index, unit, _guarded_row(engine, poses, unit, selection, warm)) for index, poses in rows)
    return out


def _guarded_row(engine, poses, unit, selection, warm):
    """One row; an unexpected failure marks the row's poses ``error`` instead of ending the sweep."""
    try:
        return _row_result(engine, poses, unit, selection, warm)
    except (KeyboardInterrupt, SystemExit):
        raise
    except Exception as exc:  # a sweep never dies on one bad row: it is marked and reported
        warm.pop(unit, None)
        msg = f"{type(exc).__name__}: {exc}"
        return {"status": np.full(len(poses), STATUS_ERROR, dtype=object), "problems": [msg] * len(poses)}


def _slice_rows(batch, k, n):
    return {name: value[k * n:(k + 1) * n] for name, value in batch.items()}


@dataclass
class SweepResult:
    """Arrays over the grid, per unit: ``data[unit][name]`` has shape ``grid.shape + (...)``.

    Angles in rad; lengths in that unit. ``status`` is ``ok``, ``unreachable``, ``singular``,
    ``invalid-selection``, ``error`` (an unexpected failure in that row, message in
    ``problems``) or ``skipped`` (not computed: the sweep was interrupted).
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
    interrupted: bool = False
    selection_study: list = None

    def to_csv(self, path):
        from .report import write_csv

        write_csv(self, path)

    def valid(self, unit):
        return self.data[unit]["status"] == "ok"


def _empty(grid, units, n_act, n_points):
    shape = grid.shape
    data = {}
    for unit in units:
        data[unit] = {
            "status": np.full(shape, STATUS_SKIPPED, dtype=object), "pose": np.full(shape + (6,), np.nan),
            "q": np.full(shape + (n_act,), np.nan), "sv_Jdh": np.full(shape + (n_act,), np.nan),
            "GT": np.full(shape + (6, 6), np.nan), "points": np.full(shape + (n_points, 3), np.nan),
            **{k: np.full(shape, np.nan) for k in ("cond_G", "cond_Jdh", "cond_fro_Jdh", "lci", "manipulability")},
        }
    return data, {unit: {} for unit in units}


def _store(data, problems, index, unit, row):
    iy, iz, irx, reverse = index
    order = slice(None, None, -1) if reverse else slice(None)
    for name, value in row.items():
        if name == "problems":
            n = len(value)
            for j, msg in enumerate(value):
                if msg:
                    problems[unit][(iy, iz, irx, n - 1 - j if reverse else j)] = msg
            continue
        data[unit][name][iy, iz, irx] = np.asarray(value)[order]


def sweep(model=None, grid=None, units=("m", "mm"), selection=None, engine="generic", jobs=1,
          progress=True, study_selections=False, ra=None, rb=None, l=None, h=None):
    """Sweep ``grid`` (default: the paper's Table 1) with the model in each of ``units``.

    Parameters
    ----------
    model : str, Path, ClosedLoopModel or analytic model, optional
        Closed-loop URDF, bundled mechanism name (default: the 2PUS-2PRS), a model from
        :func:`pm_dhj.load` (re-loaded in each unit from its file) or a closed-form model in SI
        (then ``engine`` is ``analytic``); the analytic engine takes names.
    grid : Grid or dict, optional
        Default: the paper's Table 1 workspace; a dict gives axes ``y, z, rx, ry`` in SI.
    units : tuple of "m" / "mm"
    selection : str, optional
        Extended selection spec; default the model's declared one.
    jobs : int
        Worker processes (rows are shared out); 1 runs in this process.
    study_selections : bool
        Also evaluate ``cond(J_dh)`` of every valid square selection (``--selection all``).

    Returns
    -------
    SweepResult
        On Ctrl-C the rows finished so far are kept (``interrupted=True``) and the exception
        is not propagated; callers decide what to do.
    """
    grid = as_grid(grid)
    spec = EngineSpec.of(model, engine, ra, rb, l, h)
    probe = _engine(spec, units[0])
    selection = selection or default_selection(probe)
    data, problems = _empty(grid, units, probe.n_actuated, len(probe.point_names))
    result = SweepResult(grid, tuple(units), selection, spec.kind, str(getattr(probe, "path", probe.name)),
                         probe.motion.name, probe.n_actuated, data, problems)
    rows = list(grid.rows())
    bar = tqdm(total=len(rows) * len(units), unit="row", desc="sweep", disable=not progress, leave=False)
    try:
        for index, unit, row in _run_rows(spec, units, selection, rows, jobs):
            _store(data, problems, index, unit, row)
            bar.update(1)
    except KeyboardInterrupt:
        result.interrupted = True
    finally:
        bar.close()
    if study_selections and not result.interrupted:
        from .selection_study import study

        result.selection_study = study(result, spec)
    return result


def _run_rows(spec, units, selection, rows, jobs):
    if jobs <= 1:
        warm = {}
        block = 1 if getattr(_engine(spec, units[0]), "needs_warm_start", False) else 64
        for start in range(0, len(rows), block):
            yield from _worker_rows(spec, units, selection, rows[start:start + block], warm)
        return
    bounds = np.linspace(0, len(rows), jobs * 4 + 1).astype(int)
    chunks = [rows[a:b] for a, b in zip(bounds[:-1], bounds[1:])]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(_worker_rows, spec, units, selection, chunk) for chunk in chunks if chunk]
        try:
            for fut in as_completed(futures):
                yield from fut.result()
        except KeyboardInterrupt:
            for fut in futures:
                fut.cancel()
            raise
