"""Output stage, atomic writes: a run's files appear whole or not at all and replace the last run.

Files are written into a hidden temporary folder inside ``out`` (named after the writing
process), then moved into place while SIGINT and SIGTERM are held. A manifest
(:data:`MANIFEST`) lists what a run wrote, so the next run into the same folder removes the
files it does not write again (the folder holds one run) and leaves other files alone. A
temporary folder left by a process that was killed (SIGKILL) is removed by the next run.
"""

import contextlib
import json
import os
import shutil
import tempfile
from pathlib import Path

from ..errors import InputError
from ..processes import deferred_signals, pid_alive

MANIFEST = ".pm_dhj-run.json"


def output_folder(out):
    """``out`` as a Path that can be a folder, or an InputError naming it."""
    if out is None or not str(out).strip():
        raise InputError("--out: the output folder is empty; give a folder name such as sweep_out")
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: exists and is not a folder")
    return out


@contextlib.contextmanager
def atomic_folder(out, prefix=".pm_dhj-"):
    """Yield a temporary folder inside ``out``; when the block ends, move every file in it
    into ``out`` and remove what the previous run there wrote and this one did not.

    SIGINT and SIGTERM are held until the files are in place (then raised); an exception in
    the block leaves ``out`` as it was.
    """
    out = output_folder(out)
    out.mkdir(parents=True, exist_ok=True)
    remove_stale(out, prefix)
    with deferred_signals():
        tmp = Path(tempfile.mkdtemp(prefix=f"{prefix}{os.getpid()}-", dir=out))
        try:
            yield tmp
            _install(tmp, out)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


def _install(tmp, out):
    written = sorted(item.name for item in tmp.iterdir())
    for name in written:
        os.replace(tmp / name, out / name)
    for name in sorted(set(_previous_run(out)) - set(written)):
        (out / name).unlink(missing_ok=True)
    atomic_write_text(out / MANIFEST, json.dumps(written, indent=1) + "\n")


def _previous_run(out):
    try:
        names = json.loads((out / MANIFEST).read_text())
    except (OSError, ValueError):
        return []
    # only plain names listed by a run of ours: never a path out of the folder
    return [n for n in names if isinstance(n, str) and n == Path(n).name and n != MANIFEST]


def remove_stale(folder, prefix):
    """Remove temporary folders ``<prefix><pid>-*`` in ``folder`` whose process is gone."""
    for item in Path(folder).glob(f"{prefix}*"):
        pid = item.name[len(prefix) :].split("-", 1)[0]
        if item.is_dir() and not (pid.isdigit() and pid_alive(int(pid))):
            shutil.rmtree(item, ignore_errors=True)


def atomic_write_text(path, text):
    """Write ``text`` to ``path`` through a temporary file beside it, then rename it into place."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path
