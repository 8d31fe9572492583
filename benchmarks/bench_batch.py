"""Analytic batch path (IK, G^T, J_a, J_dh, both condition numbers) vs bare NumPy.

The baseline is the least any implementation must do: ``inv`` on (N, 6, 6) plus ``svd`` on
(N, 6, 6) and (N, 4, 4), same N, same run. Last line: ``ratio=<float>`` (target <= 3).
"""

import argparse
import time

import numpy as np

from pm_dhj import Pm2PUS2PRS, evaluate


def best_of(func, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("-n", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    poses = np.zeros((args.n, 6))
    poses[:, 1] = rng.uniform(-0.05, 0.05, args.n)
    poses[:, 2] = rng.uniform(0.1, 0.2, args.n)
    poses[:, 3:5] = rng.uniform(-0.87, 0.87, (args.n, 2))
    model = Pm2PUS2PRS()
    selection = "y@(1,3); z@1; z@2; z@3"
    a6 = rng.normal(size=(args.n, 6, 6)) + 4 * np.eye(6)
    a4 = rng.normal(size=(args.n, 4, 4))

    def baseline():
        np.linalg.inv(a6)
        np.linalg.svd(a6, compute_uv=False)
        np.linalg.svd(a4, compute_uv=False)

    def pipeline():
        ev = evaluate(model, poses, selection)
        return ev.cond_G, ev.cond_Jdh

    t_base = best_of(baseline, args.repeat)
    t_pipe = best_of(pipeline, args.repeat)
    print(f"N={args.n} poses")
    print(f"numpy baseline (inv 6x6 + svd 6x6 + svd 4x4): {t_base:.3f} s")
    print(
        f"pm_dhj analytic batch (IK, G^T, J_a, S, J_dh, cond_G, cond_Jdh): {t_pipe:.3f} s "
        f"({1e6 * t_pipe / args.n:.2f} us/pose)"
    )
    print(f"ratio={t_pipe / t_base:.3f}")


if __name__ == "__main__":
    main()
