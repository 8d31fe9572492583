"""Design optimization, executors: :mod:`pm_dhj.study.executors` under its old import path.

The study's one :class:`concurrent.futures.Executor`, shared with the chunked sweep.
"""

from pm_dhj.study.executors import (
    MAX_DASK_WORKERS,
    InlineExecutor,
    close_dask,
    dask_client,
    design_executor,
    local_pool,
)

__all__ = [
    "MAX_DASK_WORKERS",
    "InlineExecutor",
    "close_dask",
    "dask_client",
    "design_executor",
    "local_pool",
]
