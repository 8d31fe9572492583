"""A 6-DoF study as a benchmark: the 6-UPS over a four-axis grid of ``--poses`` poses, chunked,
on a Dask cluster (``--dask local:2``, default) or local worker processes (``--jobs N``), the
table streamed into a Parquet dataset.

Prints the wall time, poses a second per core (poses / (wall x workers)), the cost of one
chunk, the client's peak resident memory (``ru_maxrss``) before the sweep (the cluster started, its
workers warmed up by a small sweep) and after it, and the
extrapolations: the 20^6 = 6.4e7-pose study of the issue on 64 cores from the measured cost
per pose and core, and the client's memory for 1e7 poses from its growth per pose here. Last
line: ``poses=<int> wall_s=<float> poses_per_s_per_core=<float> chunk_s=<float>
peak_rss_mb=<float> rss_per_pose_b=<float> t64_6p4e7_h=<float> rss_1e7_mb=<float>``.

The machine may be shared: the load average is printed beside the times.
"""

import argparse
import os
import resource
import sys
import tempfile
import time

import numpy as np

import pm_dhj
from pm_dhj.reports.sweep_report import write_outputs
from pm_dhj.study.executors import close_dask, dask_client


def rss_mb():
    """Peak resident memory of this process so far (Linux ``ru_maxrss``: KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def grid_of(poses):
    """A 6-UPS grid of about ``poses`` poses: x, z, rx, ry with the same count each."""
    n = max(2, round(poses**0.25))
    return {
        "x": np.linspace(-0.05, 0.05, n),
        "z": np.linspace(0.45, 0.55, n),
        "rx": np.radians(np.linspace(-20, 20, n)),
        "ry": np.radians(np.linspace(-20, 20, n)),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--poses", type=int, default=1_000_000)
    parser.add_argument("--engine", default="analytic", choices=("analytic", "generic"))
    parser.add_argument("--dask", default="local:2")
    parser.add_argument("--jobs", type=int, default=0, help="local workers instead of Dask")
    parser.add_argument("--chunk-size", type=int, default=20_000)
    parser.add_argument("--units", default="m")
    args = parser.parse_args()
    grid = grid_of(args.poses)
    n = int(np.prod([len(v) for v in grid.values()]))
    client = None
    if args.jobs:
        workers, where = args.jobs, {"jobs": args.jobs}
    else:  # the cluster started (and the workers warmed up) before the clock starts
        client, workers = dask_client(args.dask)
        where = {"client": client}
    common = {"engine": args.engine, "units": args.units, "progress": False}
    with tempfile.TemporaryDirectory() as out:
        small = grid_of(16 * workers)
        pm_dhj.sweep("6-ups", grid=small, out=out, chunk_size=8, **common, **where)
    before = rss_mb()
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        result = pm_dhj.sweep(
            "6-ups",
            grid=grid,
            out=out,
            format="parquet",
            chunk_size=args.chunk_size,
            **common,
            **where,
        )
        wall = time.perf_counter() - start
        summary = write_outputs(result, out)
        total = time.perf_counter() - start
    peak = rss_mb()
    if client is not None:
        close_dask(client)
    n_units = len(result.units)
    chunks = result.written.n_chunks if result.written is not None else 1
    per_core = n * n_units / (wall * workers)
    chunk_s = wall * workers / chunks
    per_pose = max(peak - before, 0.0) * 2**20 / (n * n_units)
    t64 = 20**6 * n_units / (per_core * 64) / 3600
    rss_1e7 = before + per_pose * 1e7 * n_units / 2**20
    ok = summary["per_unit"][result.units[0]]["n_ok"]
    print(
        f"6-UPS ({args.engine}), {n:,} poses x {n_units} unit(s), {chunks} chunks of "
        f"{args.chunk_size:,} poses, {workers} workers ({args.dask if not args.jobs else 'jobs'}); "
        f"{ok:,} ok; load {os.getloadavg()[0]:.1f}",
        file=sys.stderr,
    )
    print(
        f"sweep {wall:.1f} s (with the report {total:.1f} s); {per_core:,.0f} poses/s per "
        f"core; a chunk {chunk_s:.2f} s of one core; client peak RSS {before:.0f} MB before, "
        f"{peak:.0f} MB after ({per_pose:.0f} B a pose and unit)",
        file=sys.stderr,
    )
    print(
        f"extrapolated: 20^6 = 6.4e7 poses on 64 cores {t64:.2f} h; client RSS for 1e7 poses "
        f"{rss_1e7:.0f} MB",
        file=sys.stderr,
    )
    print(
        f"poses={n} wall_s={wall:.2f} poses_per_s_per_core={per_core:.0f} chunk_s={chunk_s:.3f} "
        f"peak_rss_mb={peak:.0f} rss_per_pose_b={per_pose:.1f} t64_6p4e7_h={t64:.3f} "
        f"rss_1e7_mb={rss_1e7:.0f}"
    )


if __name__ == "__main__":
    main()
