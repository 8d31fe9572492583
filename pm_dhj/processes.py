"""Process lifecycle: children that die with their parent, signals deferred while files are written.

Shared by the sweep's worker processes and the Meshcat server: a child polls its parent and
leaves as soon as the parent is gone (SIGTERM, SIGKILL, a crash: whatever ended it), so no
orphan is ever left behind. A signal that arrives while results are written is held until the
files are complete, then acted on.
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import os
import shutil
import signal
import sys
import tempfile
import threading
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterator, Optional

if TYPE_CHECKING:  # annotations only
    from pm_dhj.annotations import PathLike


POLL_S = 0.25
"""How often a child checks that its parent is alive."""


def watch_parent(parent_pid: int, on_gone: Any = None, interval: float = POLL_S) -> Any:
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


def worker_output(log_folder: str) -> str:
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
def sigterm_as_interrupt() -> Iterator[Any]:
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
def deferred_signals() -> Iterator[Any]:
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


def pid_alive(pid: int) -> Any:
    """True if a process ``pid`` exists (it may be another user's)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


@contextlib.contextmanager
def worker_pool(jobs: int) -> Iterator[Any]:
    """A ``multiprocessing.Pool`` of ``jobs`` workers (:func:`worker_init`: they ignore Ctrl-C
    and die with this process), terminated if the block ends by an exception, else closed.

    What the workers write to stderr is kept: logged (logger ``pm_dhj.workers``, INFO) when
    the block ends, and on a failure (not on Ctrl-C) attached to the exception as
    ``worker_output`` and as a note, so that the CLI and a traceback show it."""
    logs = tempfile.mkdtemp(prefix="pm_dhj-workers-")
    pool = multiprocessing.Pool(jobs, initializer=worker_init, initargs=(os.getpid(), logs))
    try:
        yield pool
    except BaseException as exc:
        pool.terminate()
        pool.join()
        _attach_output(exc, _logged_output(logs))
        raise
    else:
        pool.close()
        pool.join()
        _logged_output(logs)
    finally:
        shutil.rmtree(logs, ignore_errors=True)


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
