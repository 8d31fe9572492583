"""The default study (101 x 101 x 3 poses x 2 units) through both engines.

Targets: analytic <= 1 s; the URDF path (``--jobs 2``) <= 8x the analytic study of the same
run; the transmission indices (ITI/OTI/LTI and the singularity classes) cost at most 30 % of
a sweep: each engine is timed in one process with them and without them (the engines' actuation
geometry switched off, so nothing of the indices is computed), best of ``--repeat``. Output
files are not written there (that is I/O, not the study).

The main job's parts, measured in this run: the default sweep's own computation (URDF path,
one process), writing its ``sweep.csv`` (column by column, and the row-by-row reference
writer it replaced, same result), the four PNG maps, and the whole main job
(``pm-dhj sweep --out DIR``, a fresh process: import, sweep, every output) with ``--jobs 1``
and ``--jobs 2``, alternated ``--alternations`` times (best of each; the ratio is jobs 1 /
jobs 2). CPU seconds of this process are printed beside the wall times of the parts: on a
shared, loaded machine they are what the part costs. Last line:
``analytic_s=<float> generic_s=<float> transmission_overhead=<float>`` (the larger of the two
engines' ratios with / without, minus 1), then ``sweep_s csv_s csv_rows_s png_s jobs1_s
jobs2_s jobs_ratio main_over_sweep`` (``main_over_sweep``: the ``--jobs 1`` main job over the
sweep's own computation).

``--jobs 2`` runs the chunked sweep (workers compute AND write their chunks, the parent merges
the parts: pm_dhj.study.chunks). On a shared machine its wall time says little, so the CPU
seconds of the parent and of the workers are measured too (library calls, same run) and the
wall time two quiet cores would take is estimated from them: ``quiet_ratio`` = (jobs 1 CPU) /
(parent CPU + workers' CPU / 2). ``parquet_s``: the main job with ``--format parquet``.
"""

import argparse
import contextlib
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import pm_dhj
from pm_dhj.engines.analytic.base import AnalyticModel
from pm_dhj.kinematics import continuation


def timed(**kwargs):
    start = time.perf_counter()
    result = pm_dhj.sweep(progress=False, **kwargs)
    return time.perf_counter() - start, result


@contextlib.contextmanager
def without_transmission():
    """The engines give no actuation geometry: the indices are not computed."""
    generic, analytic = continuation.generic_actuation, AnalyticModel.actuation
    continuation.generic_actuation = lambda *args: None
    AnalyticModel.actuation = lambda self, ik: None
    try:
        yield
    finally:
        continuation.generic_actuation, AnalyticModel.actuation = generic, analytic


def overhead(engine, repeat):
    """``(with, without)`` seconds, best of ``repeat``, one process; the two runs alternate, so
    a burst of load on the shared machine hits both."""
    grid = {"y": [0.0], "z": [0.15]} if engine == "generic" else None
    best_with = best_without = np.inf
    for _ in range(repeat):
        best_with = min(best_with, timed(engine=engine, grid=grid)[0])
        with without_transmission():
            best_without = min(best_without, timed(engine=engine, grid=grid)[0])
    return best_with, best_without


def clocked(fn):
    """``(wall s, CPU s of this process, result)`` of ``fn()``."""
    wall, cpu = time.perf_counter(), time.process_time()
    out = fn()
    return time.perf_counter() - wall, time.process_time() - cpu, out


def outputs(repeat):
    """The default sweep's computation, its CSV (both writers) and its PNGs: best of
    ``repeat`` for the outputs, ``(wall, cpu)`` each."""
    from pm_dhj.io.tables import write_csv, write_csv_rows
    from pm_dhj.reports.sweep_report import plot_maps

    sweep_wall, sweep_cpu, result = clocked(lambda: pm_dhj.sweep(progress=False))
    parts = {"sweep": (sweep_wall, sweep_cpu)}
    with tempfile.TemporaryDirectory() as folder:
        jobs = {
            "csv": lambda: write_csv(result, Path(folder) / "sweep.csv"),
            "csv_rows": lambda: write_csv_rows(result, Path(folder) / "rows.csv"),
            "png": lambda: plot_maps(result, Path(folder)),
        }
        for name, job in jobs.items():
            runs = [clocked(job)[:2] for _ in range(1 if name == "csv_rows" else repeat)]
            parts[name] = min(runs)
        same = (Path(folder) / "sweep.csv").read_bytes() == (Path(folder) / "rows.csv").read_bytes()
    return parts, same


def main_job(jobs, *extra):
    """Wall seconds of ``pm-dhj sweep --out DIR --jobs N`` in a fresh process."""
    with tempfile.TemporaryDirectory() as folder:
        cmd = [sys.executable, "-m", "pm_dhj.cli", "sweep", "--out", folder, "--no-progress"]
        start = time.perf_counter()
        subprocess.run(
            cmd + ["--jobs", str(jobs), *extra],
            check=True,
            stdout=subprocess.DEVNULL,
            env=os.environ,
        )
        return time.perf_counter() - start


def _cpu(who):
    usage = resource.getrusage(who)
    return usage.ru_utime + usage.ru_stime


def jobs_cpu(jobs):
    """``(parent CPU s, workers' CPU s)`` of the default sweep and all its outputs (library
    calls; ``jobs`` > 1: the chunked sweep into a folder). Each call's workers have ended when
    it returns, so the children's CPU is theirs."""
    from pm_dhj.reports.sweep_report import write_outputs

    with tempfile.TemporaryDirectory() as folder:
        own, children = _cpu(resource.RUSAGE_SELF), _cpu(resource.RUSAGE_CHILDREN)
        extra = {"out": folder} if jobs > 1 else {}
        write_outputs(pm_dhj.sweep(progress=False, jobs=jobs, **extra), folder)
        return _cpu(resource.RUSAGE_SELF) - own, _cpu(resource.RUSAGE_CHILDREN) - children


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--repeat", type=int, default=4)
    parser.add_argument("--alternations", type=int, default=3)
    parser.add_argument(
        "--outputs-only", action="store_true", help="only the main job's parts and --jobs 1 vs 2"
    )
    args = parser.parse_args()
    parts, same = outputs(3)
    for name, (wall, cpu) in parts.items():
        print(f"{name}: {wall:.3f} s wall, {cpu:.3f} s CPU")
    print(f"sweep.csv: column writer = row writer, byte for byte: {same}")
    times = {1: [], 2: []}
    for _ in range(args.alternations):
        for jobs in (1, 2):
            times[jobs].append(main_job(jobs))
    print("main job --jobs 1: " + ", ".join(f"{t:.2f}" for t in times[1]) + " s")
    print("main job --jobs 2: " + ", ".join(f"{t:.2f}" for t in times[2]) + " s")
    j1, j2 = min(times[1]), min(times[2])
    parquet = main_job(1, "--format", "parquet")
    print(f"main job --format parquet (chunked, one process): {parquet:.2f} s")
    one, (parent, workers) = sum(jobs_cpu(1)), jobs_cpu(2)
    quiet = one / (parent + workers / 2)
    print(
        f"CPU: --jobs 1 {one:.2f} s; --jobs 2 parent {parent:.2f} s + workers {workers:.2f} s: "
        f"on two quiet cores {quiet:.2f}x (wall measured here {j1 / j2:.2f}x, load "
        f"{os.getloadavg()[0]:.1f})"
    )
    tail = (
        f"sweep_s={parts['sweep'][0]:.2f} csv_s={parts['csv'][0]:.3f} "
        f"csv_rows_s={parts['csv_rows'][0]:.2f} png_s={parts['png'][0]:.3f} "
        f"jobs1_s={j1:.2f} jobs2_s={j2:.2f} jobs_ratio={j1 / j2:.2f} "
        f"main_over_sweep={j1 / parts['sweep'][0]:.2f} parquet_s={parquet:.2f} "
        f"quiet_ratio={quiet:.2f}"
    )
    if args.outputs_only:
        print(tail)
        return
    t_ana, ana = timed(engine="analytic")
    t_gen, gen = timed(engine="generic", jobs=args.jobs)
    ok = ana.valid("m")
    same = all(np.array_equal(ana.data[u]["status"], gen.data[u]["status"]) for u in ("m", "mm"))
    a, g = ana.data["mm"]["cond_Jdh"][ok], gen.data["mm"]["cond_Jdh"][ok]
    rel = np.max(np.abs(g - a) / a)
    print(
        f"{ana.grid.size} poses x 2 units; generic vs analytic: same status {same}, "
        f"max rel diff cond(J_dh) {rel:.2e}"
    )
    print(
        f"analytic {t_ana:.3f} s (1 process), generic {t_gen:.2f} s ({args.jobs} jobs), "
        f"ratio {t_gen / t_ana:.2f}"
    )
    ratios = []
    for engine in ("analytic", "generic"):
        on, off = overhead(engine, args.repeat)
        ratios.append(on / off - 1)
        print(
            f"{engine}: with transmission {on:.3f} s, without {off:.3f} s, "
            f"overhead {100 * (on / off - 1):.1f} %"
        )
    print(
        f"analytic_s={t_ana:.3f} generic_s={t_gen:.2f} transmission_overhead={max(ratios):.3f} "
        + tail
    )


if __name__ == "__main__":
    main()
