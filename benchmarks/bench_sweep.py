"""The default study (101 x 101 x 3 poses x 2 units) through both engines.

Targets: analytic <= 1 s; the URDF path (``--jobs 2``) <= 8x the analytic study of the same
run; the transmission indices (ITI/OTI/LTI and the singularity classes) cost at most 30 % of
a sweep: each engine is timed in one process with them and without them (the engines' actuation
geometry switched off, so nothing of the indices is computed), best of ``--repeat``. Output
files are not written (that is I/O, not the study). Last line:
``analytic_s=<float> generic_s=<float> transmission_overhead=<float>`` (the larger of the two
engines' ratios with / without, minus 1).
"""

import argparse
import contextlib
import time

import numpy as np

import pm_dhj
from pm_dhj.kinematics import continuation
from pm_dhj.kinematics.analytic.base import AnalyticModel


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


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--repeat", type=int, default=4)
    args = parser.parse_args()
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
    print(f"analytic_s={t_ana:.3f} generic_s={t_gen:.2f} transmission_overhead={max(ratios):.3f}")


if __name__ == "__main__":
    main()
