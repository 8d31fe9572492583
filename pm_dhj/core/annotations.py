"""Type aliases of the public API's annotations (arrays use ``numpy.typing`` directly)."""

import os
from typing import Union

PathLike = Union[str, "os.PathLike[str]"]
"""A file or folder: a ``str`` or a :class:`pathlib.Path`."""

__all__ = ["PathLike"]
