"""Output stage, atomic writes: a run's files appear whole or not at all and replace the last run.

Files are written into a hidden temporary folder inside ``out`` (named after the writing
process), then moved into place while SIGINT and SIGTERM are held. A manifest
(:data:`MANIFEST`) lists what a run wrote, so the next run into the same folder removes the
files it does not write again (the folder holds one run) and leaves other files alone.

Safety rules (nothing of the user's is lost):

* the folder is checked before any computation (:func:`check_output_folder`): it can be
  created, it is no dangling link and no file, and a temporary folder can be made in it;
* a manifest is trusted only as a JSON list of plain file names; only regular files that the
  previous run listed are removed, never a folder, a link or a device;
* a user's file (or folder) that has an output's name and was not written by an earlier run
  is kept: it is renamed ``<name>.user`` (``.user-2``, ... if taken) and an
  :class:`~pm_dhj.core.errors.OutputWarning` says so;
* a temporary folder left by a process that was killed (SIGKILL) is removed by the next run,
  but only one that proves it was made by pm_dhj: named ``<prefix><pid>-<random token>`` and
  holding a marker file (:data:`~pm_dhj.core.processes.OWNER_MARKER`) with that pid and token
  (:func:`~pm_dhj.core.processes.remove_stale`). A user's folder named like one (``.sweep-backup``)
  is never touched;
* every file is written under a new random name (``tempfile.mkstemp``: ``O_EXCL``, so never
  through a link planted under a predictable name) in the target's folder, then renamed into
  place: a link at the final path is replaced, never followed.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import stat
import tempfile
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Iterator, Optional, TextIO

from pm_dhj.core.errors import InputError, OutputWarning
from pm_dhj.core.processes import OWNER_MARKER, deferred_signals, owned_folder, remove_stale

if TYPE_CHECKING:  # annotations only
    from io import TextIOWrapper

    from pm_dhj.core.annotations import PathLike


MANIFEST = ".pm_dhj-run.json"


def output_folder(out: PathLike, param: str = "out") -> Path:
    """``out`` as a Path that can be a folder, or an InputError naming it."""
    if out is None or not str(out).strip():
        raise InputError(
            f"{param}=: the output folder is empty; give a folder name such as sweep_out",
            param=param,
        )
    out = Path(out)
    if out.is_symlink() and not out.exists():
        raise InputError(f"{param}={str(out)!r}: is a symbolic link to nothing", param=param)
    if out.exists() and not out.is_dir():
        raise InputError(f"{param}={str(out)!r}: exists and is not a folder", param=param)
    return out


def check_output_folder(out: PathLike, keep: bool = False, param: str = "out") -> Path:
    """Check, before computing, that files can be written into ``out``: it is created if need
    be, and a temporary folder is made (and removed) inside it. Folders this check created are
    removed again (unless ``keep``: the caller writes there now), so a refused run leaves
    nothing behind. Returns ``out`` as a Path."""
    out = output_folder(out, param)
    missing = []
    probe = out
    while not probe.exists() and not probe.is_symlink() and probe != probe.parent:
        missing.append(probe)
        probe = probe.parent
    if not probe.is_dir():
        raise InputError(f"{param}={str(out)!r}: {probe} is not a folder", param=param)
    try:
        out.mkdir(parents=True, exist_ok=True)
        os.rmdir(tempfile.mkdtemp(prefix=".pm_dhj-probe-", dir=out))
    except OSError as exc:
        raise InputError(
            f"{param}={str(out)!r}: cannot write there ({exc.strerror or exc})", param=param
        ) from None
    finally:
        for folder in [] if keep else missing:
            with contextlib.suppress(OSError):
                folder.rmdir()
    return out


def check_output_file(path: PathLike, param: str, new_folders: bool = False) -> Path:
    """``path`` is a new path or a regular file (never a FIFO, a device, a folder or a link,
    which a write would replace or block on) in an existing folder (or, with
    ``new_folders``, one that can be created); an InputError names the caller's parameter
    ``param`` otherwise. Returns ``path`` as a Path."""
    if path is None or not str(path).strip():
        raise InputError(f"{param}=: the file name is empty", param=param)
    path = Path(path)
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        if new_folders:
            check_output_folder(path.parent, param=param)
        elif not path.parent.is_dir():
            raise InputError(
                f"{param}={str(path)!r}: the folder {path.parent} does not exist", param=param
            ) from None
        return path
    except OSError as exc:
        raise InputError(f"{param}={str(path)!r}: {exc.strerror or exc}", param=param) from None
    if not stat.S_ISREG(info.st_mode):
        kind = "a folder" if stat.S_ISDIR(info.st_mode) else "not a regular file"
        raise InputError(
            f"{param}={str(path)!r}: is {kind}; give a new file name or a regular file", param=param
        )
    return path


@contextlib.contextmanager
def atomic_folder(out: PathLike, prefix: str = ".pm_dhj-") -> Iterator[Path]:
    """Yield a temporary folder inside ``out``; when the block ends, move every file in it
    into ``out`` and remove what the previous run there wrote and this one did not.

    SIGINT and SIGTERM are held until the files are in place (then raised); an exception in
    the block leaves ``out`` as it was.
    """
    out = check_output_folder(out, keep=True)
    remove_stale(out, prefix)
    with deferred_signals(), _naming(out):
        tmp = owned_folder(out, prefix)
        try:
            yield tmp
            _install(tmp, out)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


@contextlib.contextmanager
def _naming(path):
    """An OSError without a file name (a full disk while a library writes) names ``path``."""
    try:
        yield
    except OSError as exc:
        if exc.filename:
            raise
        raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from exc


def _install(tmp, out):
    written = sorted(item.name for item in tmp.iterdir() if item.name != OWNER_MARKER)
    previous = set(_previous_run(out))
    for name in written:
        target = out / name
        if _occupied(target) and not (name in previous and _regular(target)):
            _keep_users(target)
        os.replace(tmp / name, target)
    for name in sorted(previous - set(written)):
        if _regular(out / name):
            (out / name).unlink()
    atomic_write_text(out / MANIFEST, json.dumps(written, indent=1) + "\n")


def _occupied(path):
    return path.exists() or path.is_symlink()


def _regular(path):
    try:
        return stat.S_ISREG(os.lstat(path).st_mode)
    except OSError:
        return False


def _keep_users(target):
    """Rename a user's ``target`` (an output's name, not written by us) out of the way."""
    aside, k = target.with_name(target.name + ".user"), 1
    while _occupied(aside):
        k += 1
        aside = target.with_name(f"{target.name}.user-{k}")
    os.rename(target, aside)
    warnings.warn(
        f"{target} was not written by pm_dhj: kept as {aside.name}", OutputWarning, stacklevel=4
    )


def _plain_name(name):
    return (
        isinstance(name, str)
        and name not in ("", ".", "..", MANIFEST)
        and "/" not in name
        and "\\" not in name
        and name == Path(name).name
    )


def _previous_run(out):
    """The file names the previous run's manifest lists: only a JSON list of plain names is
    trusted (never a path out of the folder, never a string read letter by letter)."""
    try:
        names = json.loads((out / MANIFEST).read_text())
    except (OSError, ValueError):
        return []
    if not isinstance(names, list):
        return []
    return [n for n in names if _plain_name(n)]


def atomic_write_text(path: PathLike, text: str) -> Path:
    """Write ``text`` to ``path`` through a new temporary file beside it, then rename it into
    place (:func:`replacing_file`)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with _naming(path), replacing_file(path) as fh:
        fh.write(text)
    return path


@contextlib.contextmanager
def replacing_file(path: PathLike, newline: Optional[str] = None) -> Iterator[TextIO]:
    """Yield a new text file (UTF-8) that replaces ``path`` when the block ends.

    The file is made by ``tempfile.mkstemp`` in ``path``'s folder: a random name opened with
    ``O_EXCL``, so never a file or link someone planted there. It gets the permissions a plain
    write would give (those of the file it replaces, else ``0o666`` less the umask) and is
    renamed onto ``path``: a link at ``path`` is replaced, never written through. If the block
    fails the temporary file is removed and ``path`` is left as it was.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline=newline) as fh:
            os.fchmod(fh.fileno(), _plain_mode(path))
            yield fh
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _plain_mode(path):
    """The permissions of the regular file ``path``, else those of a new file (umask)."""
    try:
        info = os.lstat(path)
        if stat.S_ISREG(info.st_mode):
            return stat.S_IMODE(info.st_mode)
    except OSError:
        pass
    umask = os.umask(0o022)
    os.umask(umask)
    return 0o666 & ~umask


def append_line_file(path: PathLike, newline: Optional[str] = "") -> TextIO:
    """Open the existing regular file ``path`` to append, never through a link (``O_NOFOLLOW``:
    a link put in its place is refused with an OSError)."""
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_NOFOLLOW)
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise OSError(f"{path}: not a regular file")
    return os.fdopen(fd, "a", encoding="utf-8", newline=newline)


def exclusive_file(folder: PathLike, name: str) -> TextIOWrapper:
    """Create ``folder/name`` for this run alone (``stem-2.ext``, ``stem-3.ext``, ... when
    taken), so that no run truncates or interleaves with another's file. Returns the open
    text file; its ``name`` is the path."""
    stem, dot, ext = name.rpartition(".")
    for k in range(1, 10_000):
        candidate = Path(folder) / (name if k == 1 else f"{stem}-{k}{dot}{ext}")
        try:
            return open(candidate, "x", newline="", encoding="utf-8")
        except FileExistsError:
            continue
    raise InputError(
        f"out={str(folder)!r}: 10,000 files named like {name} already; clean it up", param="out"
    )
