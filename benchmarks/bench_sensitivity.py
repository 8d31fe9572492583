"""Cost of the exact gradient of cond(J_dh) w.r.t. k parameters at a pose (issue 32, item 6).

Measured against the plain evaluation of the index at the same pose in the same run
(``pm_dhj.evaluate``: the loop closure, ``J_dh`` and its indices), on the 2PUS-2PRS:

* URDF path: ``pm_dhj.sensitivity(model, pose, wrt=<k parameters>, indices=["cond_Jdh"])``
  (it closes the loops itself, then differentiates), k = 1, 4, 8 design parameters (joint
  origins and the mechanism's own ``ra``, ``rb``, ``l``);
* the accuracy budget (``pm_dhj.differentiation.accuracy``: 4 actuators and k - 4 ... k
  tolerances) on the URDF path, and on the closed form (actuators only: the closed forms have
  no design derivatives, so their gradient w.r.t. design parameters is not measured).

Target: the gradient costs <= 2 + 0.5 k plain evaluations. Each figure is the median of
``--repeat`` timings of ``--calls`` calls, the plain and the differentiated calls interleaved
(the machine's other load hits both alike).

Last line: ``urdf_k1=<ratio> urdf_k4=<ratio> urdf_k8=<ratio> budget_k8=<ratio>
closed_form_budget=<ratio>`` (cost of the call / cost of one plain evaluation).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import pm_dhj
from pm_dhj.differentiation import accuracy, sensitivity
from pm_dhj.engines.analytic.pm_2pus_2prs import Pm2PUS2PRS

POSE = np.array([0.0, 0.03, 0.15, 0.12, -0.08, 0.0])
PARAMETERS = ("l", "slider_1.xyz[0]", "ra", "slider_2.xyz[1]", "rb", "slider_3.xyz[2]",
              "u_1_x.rpy[2]", "r_2.rpy[0]")
TOLERANCE = {"ra": 5e-5, "rb": 5e-5, "l": 1e-4, "slider_1.xyz[0]": 5e-5}


def timed(call, calls):
    start = time.perf_counter()
    for _ in range(calls):
        call()
    return (time.perf_counter() - start) / calls


def ratio(plain, other, calls, repeat):
    """Median over ``repeat`` of (time of ``other`` / time of ``plain``), interleaved."""
    plain(), other()  # warm: caches of the model, imports
    ratios, base = [], []
    for _ in range(repeat):
        t_plain = timed(plain, calls)
        ratios.append(timed(other, calls) / t_plain)
        base.append(t_plain)
    return statistics.median(ratios), statistics.median(base)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--calls", type=int, default=20)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    model = pm_dhj.load("2pus-2prs")

    def plain():
        return pm_dhj.evaluate(model, POSE[None]).cond_Jdh[0]

    figures = {}
    for k in (1, 4, 8):
        wrt = list(PARAMETERS[:k])
        r, base = ratio(plain, lambda wrt=wrt: sensitivity(model, pose=POSE, wrt=wrt,
                                                            indices=["cond_Jdh"]),
                        args.calls, args.repeat)
        figures[f"urdf_k{k}"] = r
        print(f"URDF path, gradient w.r.t. {k} parameter{'s' * (k > 1)}: {r:.2f} plain "
              f"evaluations (target <= {2 + 0.5 * k:.1f}; plain {1e3 * base:.2f} ms)")
    r, base = ratio(plain, lambda: accuracy(model, pose=POSE, resolution=1e-6,
                                            tolerance=TOLERANCE), args.calls, args.repeat)
    figures["budget_k8"] = r
    print(f"URDF path, accuracy budget (4 actuators + 4 tolerances): {r:.2f} plain evaluations "
          f"(plain {1e3 * base:.2f} ms)")
    closed = Pm2PUS2PRS()

    def plain_closed():
        return pm_dhj.evaluate(closed, POSE[None]).cond_Jdh[0]

    r, base = ratio(plain_closed, lambda: accuracy(closed, pose=POSE, resolution=1e-6),
                    args.calls, args.repeat)
    figures["closed_form_budget"] = r
    print(f"closed form, accuracy budget (4 actuators): {r:.2f} plain evaluations "
          f"(plain {1e3 * base:.3f} ms); design gradients: not implemented on closed forms")
    print(" ".join(f"{name}={value:.2f}" for name, value in figures.items()))


if __name__ == "__main__":
    main()
