"""Design optimization, executors: the study's one :class:`concurrent.futures.Executor`
(:mod:`pm_dhj.study.executors`, shared with the chunked sweep), under its old import path."""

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
