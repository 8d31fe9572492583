"""Output stage, JSON: arrays and NumPy scalars to plain JSON values (non-finite -> null)."""

from __future__ import annotations

import json
import sys
from typing import Optional, TextIO

import numpy as np


def to_jsonable(value: object) -> object:
    """Arrays -> nested lists; non-finite floats -> ``None`` (JSON has no inf/NaN); dicts,
    lists and tuples element by element; anything else as it is.

    >>> to_jsonable({"a": np.array([1.0, np.inf]), "b": np.int64(2)})
    {'a': [1.0, None], 'b': 2}
    """
    if isinstance(value, dict):
        return {k: to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, (float, np.floating)):
        return float(value) if np.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, str):
        return str(value)  # a Problem is a str subclass: plain text in JSON
    return value


def dumps(obj: object) -> str:
    """``obj`` as indented JSON text with a final newline (full float precision)."""
    return json.dumps(to_jsonable(obj), indent=1) + "\n"


def print_json(obj: object, stream: Optional[TextIO] = None) -> None:
    """Print ``obj`` as JSON to ``stream`` (default stdout)."""
    (stream or sys.stdout).write(dumps(obj))
