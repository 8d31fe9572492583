"""Model stage, native output: what Pinocchio's C++ parsers print, captured instead of shown."""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from typing import Iterator


@contextlib.contextmanager
def captured_native_stderr() -> Iterator[list[str]]:
    """Collect what C++ code (urdfdom) writes to file descriptor 2, instead of the terminal."""
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile(mode="w+b") as sink:
        os.dup2(sink.fileno(), 2)
        lines: list[str] = []
        try:
            yield lines
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            lines.extend(
                ln.strip() for ln in sink.read().decode(errors="replace").splitlines() if ln.strip()
            )
