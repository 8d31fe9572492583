"""Type aliases of the public API's annotations (``numpy.typing`` for arrays, paths, numbers)."""

import os
from typing import Any, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

PathLike = Union[str, "os.PathLike[str]"]
"""A file or folder: a ``str`` or a :class:`pathlib.Path`."""

Array = NDArray[np.float64]
"""A float array; its shape is given in the docstring (e.g. ``(N, 6, 6)``)."""

AnyArray = NDArray[Any]
"""An array of any dtype (bool masks, object arrays of statuses)."""

__all__ = ["AnyArray", "Array", "ArrayLike", "NDArray", "PathLike"]
