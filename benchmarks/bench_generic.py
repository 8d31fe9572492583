"""Per-pose cost of the generic URDF path over a grid of poses, against the closed form.

Each pose: loop closure warm-started from the neighbouring pose (the grid walked in serpentine
order, as one batch: the engine cuts it into segments of neighbouring poses and solves them
side by side), generic ``G^T``, ``J_a``, ``J_dh`` and both condition numbers. The analytic
batch path on the same poses, in the same run, gives the ratio: the two take ``--repeat``
turns back to back, and ``ratio_to_analytic`` is the median of the turns' ratios (robust to a
shared machine whose speed drifts over seconds; the best times are printed too).

The closure's kinematics come from the compiled kinematic tree (NumPy over all poses of a
batch). The same closure with the kinematics from Pinocchio pose by pose is timed too, as the
baseline of the compiled tree. ``pin_calls_per_pose`` counts the Pinocchio calls of the
closure on the default path (each pass of the Pinocchio baseline makes
``computeJointJacobians`` and, per loop, ``calc`` and ``jacobian``): 0 with the compiled
tree. Last line: ``us_per_pose=<float> ratio_to_analytic=<float> pin_calls_per_pose=<float>``
(target ratio <= 6).
"""

import argparse
import time

import numpy as np

from pm_dhj import Pm2PUS2PRS, evaluate
from pm_dhj.kinematics.batched import PoseClosure
from pm_dhj.kinematics.continuation import evaluate_poses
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
    parser.add_argument("--repeat", type=int, default=7, help="turns of each run")
    args = parser.parse_args()
    poses = serpentine_grid(args.side, args.side)
    clm, closed_form = load(BUNDLED_MODEL), Pm2PUS2PRS()
    passes = count_passes()
    (t_gen, ev, _), (t_ana, ana, ratio) = best_of_interleaved(
        args.repeat,
        lambda: evaluate(clm, poses, DEFAULT_SELECTION),
        lambda: evaluate(closed_form, poses, DEFAULT_SELECTION),
    )
    pin_calls = passes[0] * (1 + 2 * len(clm.constraint_models)) / (args.repeat * len(poses))
    passes[0] = 0
    (t_tree, _, _), (t_pin, _, pin_ratio) = best_of_interleaved(
        args.repeat,
        lambda: evaluate_poses(clm, poses),
        lambda: evaluate_poses(clm, poses, compiled=False),
    )
    baseline_calls = passes[0] * (1 + 2 * len(clm.constraint_models)) / (args.repeat * len(poses))
    ok = ana.status == "ok"
    err = np.max(np.abs(ev.cond_Jdh[ok] - ana.cond_Jdh[ok]) / ana.cond_Jdh[ok])
    print(
        f"{len(poses)} poses, {int((ev.status == 'ok').sum())} ok; max rel. diff of cond(J_dh) vs "
        f"analytic {err:.2e}"
    )
    print(
        f"generic {t_gen:.3f} s, analytic {t_ana:.4f} s (best of {args.repeat}; their ratio "
        f"{t_gen / t_ana:.2f}); median ratio of the {args.repeat} back-to-back pairs {ratio:.2f}"
    )
    print(
        f"closure + G^T: compiled tree {t_tree:.3f} s, Pinocchio per pose {t_pin:.3f} s "
        f"(median ratio {1 / pin_ratio:.2f}x; {baseline_calls:.1f} Pinocchio calls per pose)"
    )
    print(
        f"us_per_pose={1e6 * t_gen / len(poses):.1f} ratio_to_analytic={ratio:.1f} "
        f"pin_calls_per_pose={pin_calls:.1f}"
    )


def best_of_interleaved(repeat, *runs):
    """Per run, the shortest wall time of ``repeat`` tries and the last result, and the median
    over the tries of each run's time over the first run's (the runs take turns, so that the
    runs of one try share the machine's state: on a shared machine, whose speed drifts by a
    factor 1.5 over seconds, the median of those ratios is the steady figure)."""
    times, results = [[] for _ in runs], [None] * len(runs)
    for _ in range(repeat):
        for k, run in enumerate(runs):
            start = time.perf_counter()
            results[k] = run()
            times[k].append(time.perf_counter() - start)
    first = np.array(times[0])
    return [(min(t), r, float(np.median(first / np.array(t)))) for t, r in zip(times, results)]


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
