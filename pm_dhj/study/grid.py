"""Study stage, workspace grids: the task-space poses a sweep or a design study visits."""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Iterator, Optional, Protocol, Sequence, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pm_dhj.core.conventions import POSE_COORDS, MotionType, scale_poses
from pm_dhj.core.errors import InputError
from pm_dhj.core.units import length_scale
from pm_dhj.model.registry import BundledMechanism, mechanism

PAPER_RX = np.radians(np.linspace(-50, 50, 101))
PAPER_RY = np.radians(np.linspace(-50, 50, 101))
PAPER_Y = np.array([0.0])
PAPER_Z = np.linspace(0.100, 0.200, 3)
PAPER_HOME_Z = 0.15
"""The home height of the paper's 2PUS-2PRS, the middle of its z layers."""
AXES = ("y", "z", "rx", "ry")


PAPER_AXES = {"y": PAPER_Y, "z": PAPER_Z, "rx": PAPER_RX, "ry": PAPER_RY}
"""The paper's Table 1 values of each coordinate the default grid drives."""


@dataclass(frozen=True, init=False, eq=False)
class Grid:
    """Task-space grid in SI (m, rad); the paper's Table 1 workspace by default.

    Four axes: an outer one, the layers and the two axes of each map (a row runs along the
    fourth). ``coords`` names the pose coordinate each axis drives, ``("y", "z", "rx", "ry")``
    by default (poses ``(0, y, z, rx, ry, 0)``: ``x`` and ``rz`` are left to the loops); a
    planar 3-RRR's default grid drives ``("z", "rz", "x", "y")``. Coordinates no axis drives
    are 0 (dependent ones are solved by the loops).

    Axes are given in the order of ``coords``, or by the coordinate they drive:
    ``Grid(z=[0.15], rz=..., x=..., y=..., coords=("z", "rz", "x", "y"))``. A coordinate's
    values are then ``grid.z``, ``grid.rz``, ...; ``grid.axis(k)`` is the ``k``-th axis.
    An axis not given takes the paper's values of its coordinate.
    """

    axes: tuple
    coords: tuple

    def __init__(
        self, *axes: ArrayLike, coords: Sequence[str] = AXES, **by_coord: ArrayLike
    ) -> None:
        coords = _checked_coords(coords)
        if len(axes) > 4:
            raise InputError(f"Grid: {len(axes)} axes given; a grid has 4 ({', '.join(coords)})")
        values = list(axes) + [None] * (4 - len(axes))
        for name, given in by_coord.items():
            if name not in coords:
                raise InputError(
                    f"Grid: {name}= is not a coordinate of this grid ({', '.join(coords)})"
                )
            if values[coords.index(name)] is not None:
                raise InputError(f"Grid: the axis of {name} is given twice")
            values[coords.index(name)] = given
        for k, coord in enumerate(coords):
            if values[k] is None:
                if coord not in PAPER_AXES:
                    raise InputError(f"Grid: give the values of {coord} (no default)")
                values[k] = PAPER_AXES[coord].copy()
        object.__setattr__(self, "axes", tuple(np.atleast_1d(np.asarray(v, float)) for v in values))
        object.__setattr__(self, "coords", coords)

    def __getattr__(self, name):
        """``grid.y``, ``grid.rz``, ...: the values of the axis driving that coordinate."""
        if name in POSE_COORDS:
            if name in self.__dict__.get("coords", ()):
                return self.values_of(name)
            raise AttributeError(f"this grid does not drive {name} (it drives {self.coords})")
        raise AttributeError(name)

    def axis(self, k: int) -> NDArray[np.float64]:
        """Values of axis ``k`` (0..3)."""
        return self.axes[k]

    def values_of(self, coord: str) -> NDArray[np.float64]:
        """The values of the axis driving pose coordinate ``coord``."""
        return self.axes[self.coords.index(coord)]

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a) for a in self.axes)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape))

    def poses(self) -> NDArray[np.float64]:
        """Every pose of the grid, array ``shape + (6,)`` in SI (index order y, z, rx, ry)."""
        axes = np.meshgrid(*self.axes, indexing="ij")
        out = np.zeros(axes[0].shape + (6,))
        for coord, values in zip(self.coords, axes):
            out[..., POSE_COORDS.index(coord)] = values
        return out

    def rows(self) -> Iterator[tuple[tuple[int, int, int, bool], NDArray[np.float64]]]:
        """``(index, poses)`` per row; ``index`` = (iy, iz, irx, reversed), poses (n_ry, 6) SI.

        Rows run in serpentine order (every other row reversed), so that each pose is next to
        the one before it: the loop closure warm-starts from its neighbour.
        """
        poses = self.poses()
        for k, (iy, iz, irx) in enumerate(itertools.product(*(range(n) for n in self.shape[:3]))):
            row = poses[iy, iz, irx]
            yield (iy, iz, irx, k % 2 == 1), (row[::-1] if k % 2 else row)


def _checked_coords(coords):
    coords = tuple(str(c) for c in coords)
    if len(coords) != 4 or len(set(coords)) != 4 or not set(coords) <= set(POSE_COORDS):
        raise InputError(
            f"Grid: coords={coords!r}: give four distinct pose coordinates of "
            f"{', '.join(POSE_COORDS)}"
        )
    return coords


STUDIES = {
    "sweep": {"map": (0.2, 20.0, 41), "layer": (0.1, 15.0, 3)},
    "design": {"map": (0.2, 30.0, 13), "layer": (0.1, 15.0, 3)},
}
"""The default grid's spans per study: (length in model sizes, angle in deg, count) of the two
map axes and of the layers. A design study evaluates every design over its grid: coarser."""

PAPER_FAMILY = frozenset({"y", "z", "rx", "ry"})
"""The motion of the paper's mechanism (TyTzRxRy): its default grids are the paper's."""


class _Reference(Protocol):
    """What a default grid reads of a model: its motion, home pose and size (its unit's)."""

    @property
    def motion(self) -> MotionType: ...

    @property
    def home_pose(self) -> NDArray[np.float64]: ...

    @property
    def size(self) -> float: ...

    @property
    def length_unit(self) -> str: ...


def default_grid(
    source: object,
    home: Optional[ArrayLike] = None,
    size: Optional[float] = None,
    *,
    study: str = "sweep",
) -> Grid:
    """The default grid of a mechanism: a grid of its own motion (SI).

    Parameters
    ----------
    source : engine, BundledMechanism, str or design family
        An engine (its motion, home pose and size, in its unit), a bundled mechanism (its
        registry entry or name: its closed form with the default design), a design family of
        :mod:`pm_dhj.study.families` (its reference design); or a
        :class:`~pm_dhj.core.conventions.MotionType` with ``home`` (6,) and ``size`` in SI.
    study : {"sweep", "design"}
        ``"sweep"``: maps of 41 x 41 values; ``"design"`` (what ``optimize`` evaluates each
        design over): 13 x 13 (:data:`STUDIES`).

    Returns
    -------
    Grid
        The TyTzRxRy family (the paper's 2PUS-2PRS): the paper's Table 1 (sweep), or rx, ry
        at -30..30 deg in 13 values at the home height (design). Any other motion: maps over
        two of its independent coordinates (rx and ry where it drives both, else its first
        two; +-0.2 model sizes or +-20 deg about the home, design +-30 deg), three layers of a
        third (z where it drives z; +-0.1 sizes or +-15 deg) and, outermost, a coordinate at its
        home value: x, y, z for the Delta and the 3-UPU, x, y, rz for the 3-RRR, z, rx, ry for
        the 3-PRS.
    """
    if isinstance(source, MotionType):
        if home is None or size is None:
            raise InputError("default_grid(motion, home, size): give the home pose and size")
        return motion_grid(source, np.asarray(home, float), float(size), study)
    ref = _reference(source)
    scale = length_scale(ref.length_unit)
    si_home = scale_poses(ref.home_pose, 1.0 / scale)
    return motion_grid(ref.motion, si_home, ref.size / scale, study)


def _reference(source: object) -> _Reference:
    """The model whose motion, home and size a default grid follows."""
    if isinstance(source, str):
        source = mechanism(source)
    if isinstance(source, BundledMechanism):
        return cast(_Reference, source.closed_form())
    reference = getattr(source, "reference", None)
    if callable(reference):  # a design family
        return cast(_Reference, reference())
    if all(hasattr(source, k) for k in ("motion", "home_pose", "size", "length_unit")):
        return cast(_Reference, source)
    raise InputError(
        f"default_grid: {type(source).__name__} is no engine, bundled mechanism or design family"
    )


def motion_grid(
    motion: MotionType, home: NDArray[np.float64], size: float, study: str = "sweep"
) -> Grid:
    """:func:`default_grid` of ``motion`` about the SI ``home`` (6,), model size ``size`` (m)."""
    if study not in STUDIES:
        raise InputError(f"study={study!r}: use {' or '.join(STUDIES)}", param="study")
    names = [POSE_COORDS[k] for k in motion.independent]
    if set(names) == PAPER_FAMILY:
        if study == "sweep":  # the z layers follow the home height (the paper's: 0.15 m)
            shift = float(home[2]) - PAPER_HOME_Z
            return Grid(z=PAPER_Z + (shift if abs(shift) > 1e-12 * PAPER_HOME_Z else 0.0))
        angles = np.linspace(np.radians(-30.0), np.radians(30.0), 13)  # as -30deg:30deg:13
        return Grid([0.0], [home[2]], angles, angles.copy())
    maps = ["rx", "ry"] if {"rx", "ry"} <= set(names) else names[:2]
    rest = [c for c in names if c not in maps]
    layer = ["z"] if "z" in rest else rest[:1]
    free = [c for c in POSE_COORDS if c not in names] + [c for c in rest if c not in layer]
    maps = (maps + [c for c in free if c not in maps])[:2]
    free = [c for c in free if c not in maps]
    if not layer:
        layer, free = free[:1], free[1:]
    coords = (free[0], layer[0], maps[0], maps[1])
    spans = STUDIES[study]

    def values(coord, role):
        k = POSE_COORDS.index(coord)
        if role == "fixed" or coord not in names:
            return np.array([home[k]])
        length, angle, count = spans[role]
        span = length * size if k < 3 else np.radians(angle)
        return home[k] + np.linspace(-span, span, count)

    roles = ("fixed", "layer", "map", "map")
    return Grid(*(values(c, r) for c, r in zip(coords, roles)), coords=coords)


def as_grid(grid: object, default: Optional[Grid] = None) -> Grid:
    """A :class:`Grid` from a Grid, None (``default``, else the paper's workspace) or a mapping
    of SI arrays by pose coordinate, which replace those of ``default``'s axes."""
    default = default or Grid()
    if grid is None or isinstance(grid, Grid):
        return grid or default
    if not isinstance(grid, dict):
        raise InputError(
            f"grid: {type(grid).__name__} given; use a Grid or a dict of axes "
            f"{', '.join(default.coords)} (SI: m, rad)"
        )
    unknown = set(grid) - set(default.coords)
    if unknown:
        raise InputError(
            f"grid: unknown axes {sorted(unknown)}; this grid varies {', '.join(default.coords)}"
            " (SI: m, rad)"
        )
    axes = {}
    for k, v in grid.items():
        try:
            axes[k] = np.atleast_1d(np.asarray(v, dtype=float))
        except (TypeError, ValueError):
            raise InputError(f"grid: axis {k!r} is not an array of numbers") from None
        if axes[k].ndim != 1 or not axes[k].size or not np.all(np.isfinite(axes[k])):
            raise InputError(f"grid: axis {k!r} must be a non-empty 1-D array of finite values")
    slots = [axes.get(c, default.axis(n)) for n, c in enumerate(default.coords)]
    return Grid(*slots, coords=default.coords)
