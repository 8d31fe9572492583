"""Study stage, executors: where designs, or a sweep's chunks, are evaluated.

Every driver (differential evolution, Powell, NSGA-II) sees one
:class:`concurrent.futures.Executor` and the number of parts a generation is split into: the
in-process :class:`InlineExecutor`, a local process pool whose workers die with this process
(:func:`pm_dhj.core.processes.worker_executor`), or a Dask client's executor
(:meth:`distributed.Client.get_executor`, which implements the same interface). The designs of
a generation are fixed before it is evaluated, so all give the same numbers for the same seed.
"""

from __future__ import annotations

import contextlib
import logging
from concurrent.futures import Executor, Future
from typing import TYPE_CHECKING, Callable, Iterator, Optional, TypeVar

from pm_dhj.core.errors import InputError
from pm_dhj.core.processes import worker_executor

if TYPE_CHECKING:  # annotations only
    from distributed import Client

T = TypeVar("T")

MAX_DASK_WORKERS = 64
"""Most worker processes ``local:N`` starts."""


class InlineExecutor(Executor):
    """An executor that runs every task in this process as it is submitted (the default: no
    worker, no pickling), its future done on return."""

    def submit(self, fn: Callable[..., T], /, *args: object, **kwargs: object) -> Future[T]:
        """Run ``fn(*args, **kwargs)`` now; a future holding its result or its exception
        (a KeyboardInterrupt or SystemExit is raised, not held)."""
        future: Future[T] = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as exc:
            future.set_exception(exc)
        return future


@contextlib.contextmanager
def design_executor(
    jobs: int = 1,
    dask: Optional[str] = None,
    *,
    client: Optional[Client] = None,
    executor: Optional[Executor] = None,
    chunks: int = 2,
) -> Iterator[tuple[Executor, int]]:
    """The executor the designs are evaluated on, and the parts a generation is split into.

    Parameters
    ----------
    jobs : int
        More than 1: a local pool of that many worker processes (they ignore Ctrl-C and die
        with this process), a generation split in ``jobs`` parts.
    dask : str, optional
        ``local:N`` (a TLS-secured LocalCluster of N workers, :func:`dask_client`) or a
        scheduler address: its client's executor, a part per worker; closed with the block.
    client : distributed.Client, optional
        A Dask client of the caller's (left open): its executor, ``chunks`` parts.
    executor : concurrent.futures.Executor, optional
        The caller's own executor (left open), ``chunks`` parts.
    chunks : int
        Parts a generation is split into on ``client`` or ``executor``.

    Yields
    ------
    tuple of (Executor, int)
        Without any of them: the :class:`InlineExecutor`, one part.
    """
    if executor is not None:
        yield executor, chunks
    elif client is not None:
        yield client.get_executor(pure=False), chunks
    elif dask is not None:
        started, workers = dask_client(dask)
        try:
            yield started.get_executor(pure=False), workers
        finally:
            close_dask(started)
    elif jobs > 1:
        with worker_executor(jobs) as pool:
            yield pool, jobs
    else:
        yield InlineExecutor(), 1


@contextlib.contextmanager
def local_pool(jobs: int, client: Optional[Client] = None) -> Iterator[Optional[Executor]]:
    """A pool of ``jobs`` worker processes that die with this one (None for 1 job or Dask)."""
    if client is not None or jobs <= 1:
        yield None
        return
    with worker_executor(jobs) as pool:
        yield pool


class _DropAllExit(logging.Filter):
    """Drops asyncio's "Task exception was never retrieved ... AllExit" records: the gathers a
    Dask client cancels when it closes on Ctrl-C or SIGTERM, which are no error of the run."""

    def filter(self, record: logging.LogRecord) -> bool:
        exc = record.exc_info[1] if record.exc_info else None
        return type(exc).__name__ != "AllExit"


_ALL_EXIT_FILTER = _DropAllExit()


def dask_client(address: str, workers: int = 2) -> tuple[Client, int]:
    """A Dask client and its number of workers: ``local:N`` starts a LocalCluster of N
    single-threaded worker processes on this machine; anything else is a scheduler address.

    A local cluster listens on 127.0.0.1 over TLS with mutual authentication: its scheduler,
    workers and this client share a key and self-signed certificate made for this run and held
    in memory only (:meth:`distributed.security.Security.temporary`), so another local process
    (another user's, or this user's) can neither connect nor run code in the workers. A
    scheduler at a user-given address is used as it is: that cluster must be trusted, for any
    client of it runs code in its workers.
    """
    import dask  # optional heavy dependency: on demand
    from dask.distributed import Client, LocalCluster
    from distributed.security import Security

    logging.getLogger("asyncio").addFilter(_ALL_EXIT_FILTER)

    if str(address).startswith("local"):
        _, _, count = str(address).partition(":")
        try:
            n = int(count or workers)
        except ValueError:
            raise InputError(
                f"address={address!r}: write local:N, e.g. local:2", param="address"
            ) from None
        if not 1 <= n <= MAX_DASK_WORKERS:
            raise InputError(
                f"address={address!r}: N must be from 1 to {MAX_DASK_WORKERS}", param="address"
            )
        security = Security.temporary()  # needs `cryptography` (a runtime dependency)
        # The scheduler's HTTP server (plain HTTP, no TLS) serves only /health, on a free
        # loopback port: no worker list, logs or call stacks, and no clash on 8787.
        with dask.config.set({"distributed.scheduler.http.routes": ["distributed.http.health"]}):
            cluster = LocalCluster(
                n_workers=n,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                protocol="tls://",
                security=security,
                scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
                dashboard_address=None,
                # a cancelled chunk or a lost heartbeat while Ctrl-C/SIGTERM tears the cluster
                # down is no message for the user (a failing task raises in the client anyway)
                silence_logs=logging.CRITICAL,
            )
        return Client(cluster, security=security), n
    try:
        client = Client(str(address), timeout="10s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(
            f"address={address!r}: cannot reach the scheduler ({exc})", param="address"
        ) from None
    return client, max(1, len(client.scheduler_info().get("workers", {})))


def close_dask(client: Client) -> None:
    """Close a client from :func:`dask_client`, and the LocalCluster it started (its worker
    processes end with it)."""
    cluster = client.cluster  # None for a client of a remote scheduler
    client.close()
    if cluster is not None:
        cluster.close()
