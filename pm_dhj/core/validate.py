"""Validators at the public boundary: each checks one kind of input and returns it as an array.

Everything that can reach LAPACK or an iterative solver passes through one of these first:
finite, real and of sane magnitude, or a typed :class:`~pm_dhj.core.errors.InputError` that names
the input. Behind the boundary the numerics trust their inputs.
"""

from __future__ import annotations

from typing import Optional, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pm_dhj.core.conventions import LENGTH_COORDS, POSE_COORDS
from pm_dhj.core.errors import InputError, PmDhjError

MAX_MODEL_SIZES = 1e3
"""A pose's position may lie at most this many model sizes from the base."""
MAX_ANGLE = 100.0
"""Largest magnitude of a pose angle (rad): ±16 turns; beyond, sin and cos lose their meaning."""
MAX_SI = 1e6
"""Largest magnitude of any number in a model file or a geometry, in SI (m, rad)."""
MAX_POSES = 2_000_000
"""Most poses one sweep or study evaluates per unit (about 1 kB of results each)."""
MAX_COUNT = 1_000_000
"""Most values one range (``start:stop:count``) may give."""


def _complex_or_text(values):
    """True for text or complex numbers (which NumPy would silently cast or truncate)."""
    if isinstance(values, (str, bytes)):
        return True
    try:
        return bool(np.iscomplexobj(values))
    except (TypeError, ValueError):  # ragged nesting: the float conversion will say so
        return False


def real_array(values: object, what: str) -> NDArray[np.float64]:
    """``values`` as a float array of real finite numbers, or an InputError naming ``what``.

    >>> real_array([1, 2.5], "x").tolist()
    [1.0, 2.5]
    """
    if _complex_or_text(values):
        raise InputError(f"{what}: {values!r} is not real numbers")
    try:
        array = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{what}: {values!r} is not an array of real numbers") from None
    if not np.all(np.isfinite(array)):
        raise InputError(f"{what}: {values!r} is not finite")
    return array


def finite_si(
    values: object,
    name: str,
    *,
    scale: float = 1.0,
    shape: Optional[tuple[int, ...]] = None,
    where: str = "",
    error: type[PmDhjError] = InputError,
) -> NDArray[np.float64]:
    """``values`` as a float array of real, finite numbers of sane magnitude, else an error
    that names ``name`` (and the first bad element).

    The one check of numbers that come from a model file, a geometry or a joint vector:
    every value finite and at most :data:`MAX_SI` ``* scale`` in magnitude (``scale`` is the
    length unit in SI's stead, e.g. 1000 where the numbers are mm).

    Parameters
    ----------
    values : array_like
        The numbers (a scalar, a sequence, an array or text NumPy cannot read as numbers).
    name : str
        What they are: the API parameter (``"points"``), the attribute (``"xyz"``), the key.
        An :class:`~pm_dhj.core.errors.InputError` carries it as ``param``.
    scale : float, optional
        The unit of ``values`` in SI: the bound is ``MAX_SI * scale``.
    shape : tuple of int, optional
        The shape ``values`` must have (e.g. ``(3,)``); any shape where omitted.
    where : str, optional
        Where the numbers were read (``"m.urdf:12"``), the message's prefix.
    error : type, optional
        The error raised: :class:`~pm_dhj.core.errors.InputError` for an API argument (the
        default), :class:`~pm_dhj.core.errors.ModelError` for a file's numbers.

    Returns
    -------
    numpy.ndarray
        ``values`` as a new float64 array.

    Raises
    ------
    InputError or ``error``
        Text, complex numbers, a wrong shape, a non-finite number or one beyond the bound.

    Examples
    --------
    >>> finite_si([0.1, 0.2, 0.3], "xyz", shape=(3,)).tolist()
    [0.1, 0.2, 0.3]
    >>> finite_si([0.0, 2e6], "xyz")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    pm_dhj.core.errors.InputError: xyz=[0.0, 2000000.0]: element 1 (2e+06) is beyond 1e+06 ...
    """
    head = f"{where}: " if where else ""

    def fail(reason: str) -> PmDhjError:
        text = f"{head}{name}={_shown(values)}: {reason}"
        return error(text, param=name) if issubclass(error, InputError) else error(text)

    if _complex_or_text(values):
        raise fail("not real numbers")
    try:
        array = np.array(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise fail("not an array of real numbers") from None
    if shape is not None and array.shape != tuple(shape):
        raise fail(f"shape {array.shape}, need {tuple(shape)}")
    flat = array.reshape(-1)
    bad = np.flatnonzero(~np.isfinite(flat))
    if bad.size:
        raise fail(_element(array, int(bad[0])) + " is not finite")
    limit = MAX_SI * scale
    beyond = np.flatnonzero(np.abs(flat) > limit)
    if beyond.size:
        k = int(beyond[0])
        units = "SI units: m, rad" if scale == 1.0 else f"{MAX_SI:g} in SI units"
        raise fail(f"{_element(array, k)} ({flat[k]:g}) is beyond {limit:g} ({units})")
    return array


def _shown(values: object) -> str:
    """``values`` as the message shows it: a list for an array, short."""
    text = repr(values.tolist() if isinstance(values, np.ndarray) else values)
    return text if len(text) <= 80 else text[:77] + "..."


def _element(array: NDArray[np.float64], k: int) -> str:
    """The element with flat index ``k``, as a message names it."""
    if array.ndim == 0:
        return "the value"
    index = np.unravel_index(k, array.shape)
    return f"element {index[0] if array.ndim == 1 else tuple(int(i) for i in index)}"


def positive_length(value: object, what: str, limit: float = MAX_SI) -> float:
    """A real, finite, positive length up to ``limit``, as a float.

    >>> positive_length(0.2, "ra")
    0.2
    """
    if isinstance(value, bool):
        raise InputError(f"{what}: {value!r} is not a length")
    length = real_array(value, what)
    if length.ndim != 0 or not 0 < float(length) <= limit:
        raise InputError(f"{what}: must be a positive length up to {limit:g}, got {value!r}")
    return float(length)


def check_poses(poses: Union[ArrayLike, str]) -> NDArray[np.float64]:
    """``poses`` as a float array (N >= 1, 6) of finite ``x, y, z, rx, ry, rz``.

    >>> check_poses([0, 0, 0.15, 0, 0, 0]).shape
    (1, 6)
    """
    if _complex_or_text(poses):
        raise InputError(
            "poses: not an array of numbers (real); give shape (N, 6): x, y, z, rx, ry, rz"
        )
    try:
        poses = np.atleast_2d(np.asarray(poses, dtype=float))
    except (TypeError, ValueError):
        raise InputError(
            "poses: not an array of numbers; give shape (N, 6): x, y, z, rx, ry, rz"
        ) from None
    if poses.ndim != 2 or poses.shape[1] != 6:
        raise InputError(f"poses: shape {poses.shape}; give (N, 6): x, y, z, rx, ry, rz")
    if not len(poses):
        raise InputError("poses: none given; give at least one (N >= 1, 6)")
    bad = np.flatnonzero(~np.all(np.isfinite(poses), axis=1))
    if bad.size:
        raise InputError(f"poses: pose {bad[0]} is not finite: {poses[bad[0]].tolist()}")
    return poses


def check_pose_magnitudes(
    poses: NDArray[np.float64], size: float, unit: str
) -> NDArray[np.float64]:
    """Poses (N, 6) whose positions lie within :data:`MAX_MODEL_SIZES` model sizes ``size``
    (in ``unit``) and whose angles within :data:`MAX_ANGLE` rad; else an InputError naming the
    pose and the coordinate. Returns ``poses``."""
    limits = np.array([MAX_MODEL_SIZES * size] * 3 + [MAX_ANGLE] * 3)
    beyond = np.abs(poses) > limits
    if beyond.any():
        i, k = np.argwhere(beyond)[0]
        name = POSE_COORDS[k]
        bound = (
            f"{MAX_MODEL_SIZES:g} model sizes ({size:g} {unit})"
            if name in LENGTH_COORDS
            else f"{MAX_ANGLE:g} rad"
        )
        raise InputError(f"pose {i}: {name} = {poses[i, k]:g} is beyond {bound}")
    return poses


def check_count(count: int, limit: int, what: str) -> int:
    """A number of poses or designs up to ``limit``, else an InputError with both numbers."""
    if count > limit:
        raise InputError(
            f"{what}: {count:,} is more than the limit of {limit:,}; use a coarser grid"
        )
    return count
