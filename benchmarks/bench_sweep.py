"""The default study (101 x 101 x 3 poses x 2 units) through both engines.

Targets: analytic <= 1 s; the URDF path (``--jobs 2``) <= 8x the analytic study of the same
run. Output files are not written (that is I/O, not the study). Last line:
``analytic_s=<float> generic_s=<float>``.
"""

import argparse
import time

import numpy as np

import pm_dhj


def timed(**kwargs):
    start = time.perf_counter()
    result = pm_dhj.sweep(progress=False, **kwargs)
    return time.perf_counter() - start, result


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--jobs", type=int, default=2)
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
    print(f"analytic_s={t_ana:.3f} generic_s={t_gen:.2f}")


if __name__ == "__main__":
    main()
