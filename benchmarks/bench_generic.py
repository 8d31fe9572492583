"""Per-pose cost of the generic URDF path over a grid of poses.

Each pose: loop closure warm-started from the neighbouring pose (grid walked in serpentine
order), generic ``G^T``, ``J_a``, ``J_dh`` and both condition numbers. The analytic batch
path on the same poses gives the ratio. Last line: ``us_per_pose=<float> ratio_to_analytic=<float>``
(target <= 250 us/pose).
"""

import argparse
import time

import numpy as np

from pm_dhj import Pm2PUS2PRS, evaluate
from pm_dhj.model import BUNDLED_MODEL, load

DEFAULT_SELECTION = "y@(1,3); z@1; z@2; z@3"


def serpentine_grid(n_rx, n_ry, z=0.15, y=0.01):
    rx = np.radians(np.linspace(-50, 50, n_rx))
    ry = np.radians(np.linspace(-50, 50, n_ry))
    return np.array(
        [[0, y, z, a, b, 0] for i, a in enumerate(rx) for b in (ry if i % 2 == 0 else ry[::-1])]
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument(
        "--side", type=int, default=50, help="grid is side x side poses (default 2,500)"
    )
    args = parser.parse_args()
    poses = serpentine_grid(args.side, args.side)
    clm = load(BUNDLED_MODEL)
    start = time.perf_counter()
    ev = evaluate(clm, poses, DEFAULT_SELECTION)
    t_gen = time.perf_counter() - start
    start = time.perf_counter()
    ana = evaluate(Pm2PUS2PRS(), poses, DEFAULT_SELECTION)
    t_ana = time.perf_counter() - start
    ok = ana.status == "ok"
    err = np.max(np.abs(ev.cond_Jdh[ok] - ana.cond_Jdh[ok]) / ana.cond_Jdh[ok])
    print(
        f"{len(poses)} poses, {int((ev.status == 'ok').sum())} ok; max rel. diff of cond(J_dh) vs "
        f"analytic {err:.2e}"
    )
    print(f"generic {t_gen:.3f} s, analytic {t_ana:.4f} s")
    print(f"us_per_pose={1e6 * t_gen / len(poses):.1f} ratio_to_analytic={t_gen / t_ana:.1f}")


if __name__ == "__main__":
    main()
