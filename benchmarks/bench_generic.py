"""Per-pose cost of the generic URDF path over a grid of poses, against the closed form.

Each pose: loop closure warm-started from the neighbouring pose (the grid walked in serpentine
order, as one batch: the engine cuts it into segments of neighbouring poses and solves them
side by side), generic ``G^T``, ``J_a``, ``J_dh`` and both condition numbers. The analytic
batch path on the same poses, in the same run, gives the ratio. ``pin_calls_per_pose`` counts
the Pinocchio calls of the closure (each pass: ``computeJointJacobians`` and, per loop,
``calc`` and ``jacobian``), the floor of this design. Last line:
``us_per_pose=<float> ratio_to_analytic=<float> pin_calls_per_pose=<float>`` (target ratio <= 6).
"""

import argparse
import time

import numpy as np

from pm_dhj import Pm2PUS2PRS, evaluate
from pm_dhj.kinematics.batched import PoseClosure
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
    passes = count_passes()
    start = time.perf_counter()
    ev = evaluate(clm, poses, DEFAULT_SELECTION)
    t_gen = time.perf_counter() - start
    pin_calls = passes[0] * (1 + 2 * len(clm.constraint_models)) / len(poses)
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
    print(f"closure passes per pose {passes[0] / len(poses):.2f}")
    print(
        f"us_per_pose={1e6 * t_gen / len(poses):.1f} ratio_to_analytic={t_gen / t_ana:.1f} "
        f"pin_calls_per_pose={pin_calls:.1f}"
    )


def count_passes():
    """Count the closure's per-pose Pinocchio passes (a wrapper, this benchmark only)."""
    counter = [0]
    original = PoseClosure._pinocchio_pass

    def counted(self, *args):
        counter[0] += 1
        return original(self, *args)

    PoseClosure._pinocchio_pass = counted
    return counter


if __name__ == "__main__":
    main()
