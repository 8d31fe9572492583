"""Process lifecycle: children that die with their parent, signals deferred while files are written.

Shared by the sweep's and the optimizer's worker processes and the Meshcat server: a child
polls its parent and leaves as soon as the parent is gone (SIGTERM, SIGKILL, a crash: whatever
ended it), so no orphan is ever left behind. A signal that arrives while results are written
is held until the files are complete, then acted on.
"""

from __future__ import annotations

import contextlib
import json
import logging
import multiprocessing
import multiprocessing.pool
import os
import re
import secrets
import shutil
import signal
import socket
import stat
import sys
import tempfile
import threading
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Iterator, Optional

if TYPE_CHECKING:  # annotations only
    from pm_dhj.core.annotations import PathLike


POLL_S = 0.25
"""How often a child checks that its parent is alive."""


def watch_parent(
    parent_pid: int, on_gone: Optional[Callable[[], object]] = None, interval: float = POLL_S
) -> threading.Thread:
    """Start a daemon thread that calls ``on_gone()`` (default: ``os._exit(1)``) once the
    process ``parent_pid`` is no longer this process's parent."""

    def watch():
        while os.getppid() == parent_pid:
            threading.Event().wait(interval)
        (on_gone or (lambda: os._exit(1)))()

    thread = threading.Thread(target=watch, name="pm_dhj-watch-parent", daemon=True)
    thread.start()
    return thread


def worker_init(parent_pid: int, log_folder: Optional[PathLike] = None) -> None:
    """Initializer of a worker process: die with the parent; leave Ctrl-C to the parent, which
    keeps the finished rows and terminates the workers. Its stderr (Python's and the C
    libraries' file descriptor 2) goes to ``log_folder/worker-<pid>.log``, which the parent
    logs and shows if the run fails (:func:`worker_pool`)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if log_folder is not None:
        log = open(Path(log_folder) / f"worker-{os.getpid()}.log", "a", buffering=1)
        os.dup2(log.fileno(), 2)
        sys.stderr = log  # kept open for the worker's life
    watch_parent(parent_pid)


LOG = logging.getLogger("pm_dhj.workers")
MAX_WORKER_OUTPUT = 4000
"""Characters of the workers' stderr shown with a failed run (the end of it)."""


def worker_output(log_folder: PathLike) -> str:
    """The workers' stderr so far, one block per worker that wrote anything ("" if none)."""
    blocks = []
    for path in sorted(Path(log_folder).glob("worker-*.log")):
        text = path.read_text(errors="replace").strip()
        if text:
            blocks.append(f"[{path.stem}] {text}")
    text = "\n".join(blocks)
    return text if len(text) <= MAX_WORKER_OUTPUT else "..." + text[-MAX_WORKER_OUTPUT:]


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that finished work is kept and written."""

    signal = signal.SIGTERM


def _raise_terminated(signum, frame):
    raise Terminated()


@contextlib.contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """Within the block SIGTERM raises :class:`Terminated` (a KeyboardInterrupt): long work
    stops as on Ctrl-C. Outside the main thread it does nothing."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


@contextlib.contextmanager
def deferred_signals() -> Iterator[None]:
    """Hold SIGINT and SIGTERM until the block is done (a file set is written whole), then
    raise KeyboardInterrupt (or :class:`Terminated`) for the first one received."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received = []
    handlers = {
        sig: signal.signal(sig, lambda s, f: received.append(s))
        for sig in (signal.SIGINT, signal.SIGTERM)
    }
    try:
        yield
    finally:
        for sig, handler in handlers.items():
            signal.signal(sig, handler)
    if received:
        raise Terminated() if received[0] == signal.SIGTERM else KeyboardInterrupt()


def pid_alive(pid: int) -> bool:
    """True if a process ``pid`` exists (it may be another user's)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


OWNER_MARKER = ".pm_dhj-owner"
"""The file inside each temporary folder pm_dhj makes (:func:`owned_folder`): JSON with the
writing process's ``pid``, ``host`` and the random ``token`` that ends the folder's name. A
later run removes a folder only with this proof that a pm_dhj process made it."""


def owned_folder(parent: PathLike, prefix: str) -> Path:
    """Create a private folder ``parent/<prefix><pid>-<token>`` (mode 0700, a new random
    32-hex ``token``, never an existing name or a link) holding the :data:`OWNER_MARKER`
    that proves it is this process's, so that :func:`remove_stale` can remove it once the
    process is gone (a SIGKILL skips every ``finally``). Returns its path."""
    for _ in range(100):
        token = secrets.token_hex(16)
        folder = Path(parent) / f"{prefix}{os.getpid()}-{token}"
        try:
            os.mkdir(folder, 0o700)
        except FileExistsError:
            continue
        break
    else:  # pragma: no cover - 100 collisions of 128 random bits
        raise FileExistsError(f"{parent}: cannot make a new folder named {prefix}*")
    marker = {"pid": os.getpid(), "host": socket.gethostname(), "token": token}
    fd = os.open(folder / OWNER_MARKER, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "w", encoding="utf-8") as fh:
        json.dump(marker, fh)
    return folder


def _proven_ours(folder: Path, pid: int, token: str) -> bool:
    """True where ``folder`` is a real folder (not a link) of this user whose marker (a regular
    file) names ``pid``, this host and ``token``: made by :func:`owned_folder`."""
    try:
        info = os.lstat(folder)
        if not stat.S_ISDIR(info.st_mode) or info.st_uid != os.getuid():
            return False
        marker = folder / OWNER_MARKER
        if not stat.S_ISREG(os.lstat(marker).st_mode):
            return False
        with open(marker, encoding="utf-8") as fh:
            found = json.loads(fh.read(1000))
    except (OSError, ValueError):
        return False
    return isinstance(found, dict) and found == {
        "pid": pid,
        "host": socket.gethostname(),
        "token": token,
    }


def remove_stale(parent: PathLike, prefix: str) -> list[Path]:
    """Remove the folders ``<prefix><pid>-<token>`` in ``parent`` that :func:`owned_folder`
    made for a process that is gone (killed before it could clean up). Only a folder whose
    marker proves it ours is removed (an empty one with such a name is too: its process died
    before writing the marker); anything else of that name, a user's folder, a link, another
    user's or a live process's folder, is left alone. Returns the folders removed."""
    pattern = re.compile(re.escape(prefix) + r"(\d{1,10})-([0-9a-f]{32})")
    removed: list[Path] = []
    try:
        names = os.listdir(parent)
    except OSError:
        return removed
    for name in names:
        match = pattern.fullmatch(name)
        if not match or pid_alive(int(match[1])):
            continue
        folder = Path(parent) / name
        if _proven_ours(folder, int(match[1]), match[2]):
            shutil.rmtree(folder, ignore_errors=True)
        else:
            try:  # only an empty folder: the process died between mkdir and the marker
                if os.lstat(folder).st_uid != os.getuid():
                    continue
                os.rmdir(folder)
            except OSError:
                continue
        if not os.path.lexists(folder):
            removed.append(folder)
    return removed


WORKER_LOGS = "pm_dhj-workers-"
"""Prefix of the workers' log folders in the temporary folder (:func:`worker_pool`)."""


@contextlib.contextmanager
def _worker_logs() -> Iterator[Path]:
    """The workers' log folder (:func:`owned_folder` in the temporary folder), removed when the
    block ends; one left by a killed run is removed first. An exception of the block (not
    Ctrl-C) gets the workers' stderr attached (``worker_output`` and a note)."""
    remove_stale(tempfile.gettempdir(), WORKER_LOGS)
    logs = owned_folder(tempfile.gettempdir(), WORKER_LOGS)
    try:
        yield logs
    except BaseException as exc:
        _attach_output(exc, _logged_output(logs))
        raise
    else:
        _logged_output(logs)
    finally:
        shutil.rmtree(logs, ignore_errors=True)


@contextlib.contextmanager
def worker_pool(jobs: int) -> Iterator[multiprocessing.pool.Pool]:
    """A ``multiprocessing.Pool`` of ``jobs`` workers (:func:`worker_init`: they ignore Ctrl-C
    and die with this process), terminated if the block ends by an exception, else closed.

    What the workers write to stderr is kept: logged (logger ``pm_dhj.workers``, INFO) when
    the block ends, and on a failure (not on Ctrl-C) attached to the exception as
    ``worker_output`` and as a note, so that the CLI and a traceback show it.

    The workers' logs are kept in a folder of :func:`owned_folder` in the temporary folder,
    removed when the block ends; one left by a killed run is removed by the next pool."""
    with _worker_logs() as logs:
        pool = multiprocessing.Pool(jobs, initializer=worker_init, initargs=(os.getpid(), logs))
        try:
            yield pool
        except BaseException:
            pool.terminate()
            pool.join()
            raise
        else:
            pool.close()
            pool.join()


@contextlib.contextmanager
def worker_executor(jobs: int) -> Iterator[ProcessPoolExecutor]:
    """A :class:`concurrent.futures.ProcessPoolExecutor` of ``jobs`` workers, like
    :func:`worker_pool`'s: they ignore Ctrl-C and die with this process (:func:`worker_init`),
    their stderr is kept the same way; on an exception of the block (Ctrl-C included) they are
    terminated at once, else shut down when their tasks are done."""
    with _worker_logs() as logs:
        executor = ProcessPoolExecutor(
            jobs, initializer=worker_init, initargs=(os.getpid(), logs)
        )
        try:
            yield executor
        except BaseException:
            _terminate(executor)
            raise
        else:
            executor.shutdown(wait=True)


def _terminate(executor: ProcessPoolExecutor) -> None:
    """End the workers of ``executor`` now: their running tasks are dropped, queued ones
    cancelled (``terminate_workers`` of Python 3.14, by hand before)."""
    if hasattr(executor, "terminate_workers"):  # Python 3.14
        executor.terminate_workers()
        return
    processes = list((executor._processes or {}).values())  # no public handle before 3.14
    executor.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.terminate()
    for process in processes:
        process.join()


def _logged_output(logs):
    """The workers' stderr (:func:`worker_output`), logged once if there is any."""
    text = worker_output(logs)
    if text:
        LOG.info("the workers wrote to stderr:\n%s", text)
    return text


def _attach_output(exc, text):
    if not text or isinstance(exc, KeyboardInterrupt):
        return
    exc.worker_output = text
    if hasattr(exc, "add_note"):  # Python 3.11
        exc.add_note(f"worker stderr:\n{text}")
