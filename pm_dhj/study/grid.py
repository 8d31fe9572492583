"""Study stage, workspace grids: the task-space poses a sweep or a design study visits."""

import itertools
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError

PAPER_RX = np.radians(np.linspace(-50, 50, 101))
PAPER_RY = np.radians(np.linspace(-50, 50, 101))
PAPER_Y = np.array([0.0])
PAPER_Z = np.linspace(0.100, 0.200, 3)
AXES = ("y", "z", "rx", "ry")


@dataclass(frozen=True)
class Grid:
    """Task-space grid in SI (m, rad); the paper's Table 1 workspace by default.

    Poses are ``(0, y, z, rx, ry, 0)``: ``x`` and ``rz`` are left to the loops.
    """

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

    def poses(self):
        """Every pose of the grid, array ``shape + (6,)`` in SI (index order y, z, rx, ry)."""
        y, z, rx, ry = np.meshgrid(self.y, self.z, self.rx, self.ry, indexing="ij")
        out = np.zeros(y.shape + (6,))
        out[..., 1], out[..., 2], out[..., 3], out[..., 4] = y, z, rx, ry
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


def as_grid(grid):
    """A :class:`Grid` from a Grid, None (the paper's workspace) or a mapping of SI arrays."""
    if grid is None or isinstance(grid, Grid):
        return grid or Grid()
    if not isinstance(grid, dict):
        raise InputError(
            f"grid: {type(grid).__name__} given; use a Grid or a dict of axes "
            f"{', '.join(AXES)} (SI: m, rad)"
        )
    unknown = set(grid) - set(AXES)
    if unknown:
        raise InputError(
            f"grid: unknown axes {sorted(unknown)}; use {', '.join(AXES)} (SI: m, rad)"
        )
    axes = {}
    for k, v in grid.items():
        try:
            axes[k] = np.atleast_1d(np.asarray(v, dtype=float))
        except (TypeError, ValueError):
            raise InputError(f"grid: axis {k!r} is not an array of numbers") from None
        if axes[k].ndim != 1 or not axes[k].size or not np.all(np.isfinite(axes[k])):
            raise InputError(f"grid: axis {k!r} must be a non-empty 1-D array of finite values")
    return Grid(**axes)
