"""Process lifecycle: children that die with their parent, signals deferred while files are written.

Shared by the sweep's worker processes and the Meshcat server: a child polls its parent and
leaves as soon as the parent is gone (SIGTERM, SIGKILL, a crash: whatever ended it), so no
orphan is ever left behind. A signal that arrives while results are written is held until the
files are complete, then acted on.
"""

import contextlib
import multiprocessing
import os
import signal
import sys
import threading

POLL_S = 0.25
"""How often a child checks that its parent is alive."""


def watch_parent(parent_pid, on_gone=None, interval=POLL_S):
    """Start a daemon thread that calls ``on_gone()`` (default: ``os._exit(1)``) once the
    process ``parent_pid`` is no longer this process's parent."""

    def watch():
        while os.getppid() == parent_pid:
            threading.Event().wait(interval)
        (on_gone or (lambda: os._exit(1)))()

    thread = threading.Thread(target=watch, name="pm_dhj-watch-parent", daemon=True)
    thread.start()
    return thread


def worker_init(parent_pid):
    """Initializer of a worker process: die with the parent; leave Ctrl-C to the parent, which
    keeps the finished rows and terminates the workers."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    # A worker reports its failures to the parent through the pool; what it could still print
    # itself is the broken pipe of a parent that was killed, in the instant before it leaves.
    sys.stderr = open(os.devnull, "w")  # kept open for the worker's life
    watch_parent(parent_pid)


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that finished work is kept and written."""

    signal = signal.SIGTERM


def _raise_terminated(signum, frame):
    raise Terminated()


@contextlib.contextmanager
def sigterm_as_interrupt():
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
def deferred_signals():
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


def pid_alive(pid):
    """True if a process ``pid`` exists (it may be another user's)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


@contextlib.contextmanager
def worker_pool(jobs):
    """A ``multiprocessing.Pool`` of ``jobs`` workers (:func:`worker_init`: they ignore Ctrl-C
    and die with this process), terminated if the block ends by an exception, else closed."""
    pool = multiprocessing.Pool(jobs, initializer=worker_init, initargs=(os.getpid(),))
    try:
        yield pool
    except BaseException:
        pool.terminate()
        raise
    else:
        pool.close()
    finally:
        pool.join()
