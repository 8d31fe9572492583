"""Study stage, workspace grids: the task-space poses a sweep or a design study visits."""

import itertools
from dataclasses import dataclass, field

import numpy as np

from ..conventions import POSE_COORDS
from ..errors import InputError

PAPER_RX = np.radians(np.linspace(-50, 50, 101))
PAPER_RY = np.radians(np.linspace(-50, 50, 101))
PAPER_Y = np.array([0.0])
PAPER_Z = np.linspace(0.100, 0.200, 3)
AXES = ("y", "z", "rx", "ry")


@dataclass(frozen=True)
class Grid:
    """Task-space grid in SI (m, rad); the paper's Table 1 workspace by default.

    Four axes: an outer one (``y``), the layers (``z``) and the two axes of each map (``rx``,
    ``ry``; a row runs along ``ry``). ``coords`` names the pose coordinate each axis drives,
    ``("y", "z", "rx", "ry")`` by default (poses ``(0, y, z, rx, ry, 0)``: ``x`` and ``rz``
    are left to the loops); a planar 3-RRR's default grid drives ``("z", "rz", "x", "y")``.
    Coordinates no axis drives are 0 (dependent ones are solved by the loops).
    """

    y: np.ndarray = field(default_factory=lambda: PAPER_Y.copy())
    z: np.ndarray = field(default_factory=lambda: PAPER_Z.copy())
    rx: np.ndarray = field(default_factory=lambda: PAPER_RX.copy())
    ry: np.ndarray = field(default_factory=lambda: PAPER_RY.copy())
    coords: tuple = AXES

    def axis(self, k):
        """Values of axis ``k`` (0..3)."""
        return (self.y, self.z, self.rx, self.ry)[k]

    def values_of(self, coord):
        """The values of the axis driving pose coordinate ``coord``."""
        return self.axis(self.coords.index(coord))

    @property
    def shape(self):
        return (len(self.y), len(self.z), len(self.rx), len(self.ry))

    @property
    def size(self):
        return int(np.prod(self.shape))

    def poses(self):
        """Every pose of the grid, array ``shape + (6,)`` in SI (index order y, z, rx, ry)."""
        axes = np.meshgrid(self.y, self.z, self.rx, self.ry, indexing="ij")
        out = np.zeros(axes[0].shape + (6,))
        for coord, values in zip(self.coords, axes):
            out[..., POSE_COORDS.index(coord)] = values
        return out

    def rows(self):
        """``(index, poses)`` per row; ``index`` = (iy, iz, irx, reversed), poses (n_ry, 6) SI.

        Rows run in serpentine order (every other row reversed), so that each pose is next to
        the one before it: the loop closure warm-starts from its neighbour.
        """
        poses = self.poses()
        for k, (iy, iz, irx) in enumerate(itertools.product(*(range(n) for n in self.shape[:3]))):
            row = poses[iy, iz, irx]
            yield (iy, iz, irx, k % 2 == 1), (row[::-1] if k % 2 else row)


def default_grid(motion, home, size):
    """The default grid of a mechanism: the paper's where its motion drives ``z, rx, ry``
    (TyTzRxRy, TzRxRy, 6 DoF); else maps over two independent coordinates (41 x 41 values,
    +-0.2 model sizes or +-20 deg about ``home``) in three layers of a third (+-0.1 sizes or
    +-15 deg) and, outermost, a coordinate at its home value."""
    names = [POSE_COORDS[k] for k in motion.independent]
    if {"z", "rx", "ry"} <= set(names):
        return Grid()
    free = [c for c in POSE_COORDS if c not in names]
    coords = (names[2:] + free)[:2][::-1] + names[:2]
    if len(names) < 3:
        coords = [free[0], free[1]] + names[:2]
    spans = {"map": (0.2 * size, np.radians(20.0), 41), "layer": (0.1 * size, np.radians(15.0), 3)}

    def values(coord, role):
        k = POSE_COORDS.index(coord)
        if role == "fixed" or coord not in names:
            return np.array([home[k]])
        length, angle, count = spans[role]
        span = length if k < 3 else angle
        return home[k] + np.linspace(-span, span, count)

    roles = ("fixed", "layer", "map", "map")
    axes = [values(c, r) for c, r in zip(coords, roles)]
    return Grid(*axes, coords=tuple(coords))


def as_grid(grid, default=None):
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
