"""Design evaluations per second of a 3-parameter differential evolution of the 2PUS-2PRS.

Closed form over the paper's rotational workspace sampled with 2,025 poses (45 x 45, y 10 mm,
z 150 mm), and the URDF path (each design generated, loaded and swept) over 500 poses.
Targets: >= 30 designs/s on the closed form, >= 1 design/s on the URDF path (2 cores: two worker
processes, ``jobs=2``; one process measured in the same run as the baseline).
Last line: ``designs_per_s=<float> pose_evals_per_s=<float>`` (closed form, 2 processes).
"""

import argparse
import time

import numpy as np

from pm_dhj.study.grid import Grid
from pm_dhj.study.optimize import DesignProblem, optimize_design

BOUNDS = {"ra": (0.15, 0.25), "rb": (0.35, 0.55), "l": (0.5, 0.9)}


def grid(side):
    axis = np.radians(np.linspace(-50, 50, side))
    return Grid(y=np.array([0.01]), z=np.array([0.15]), rx=axis, ry=axis)


def rate(engine, side, budget, jobs=2):
    problem = DesignProblem("2pus-2prs", BOUNDS, grid(side), engine=engine)
    start = time.perf_counter()
    result = optimize_design(problem, units="m", budget=budget, seed=1, progress=False, jobs=jobs)
    seconds = time.perf_counter() - start
    designs = result.best["m"]["evaluations"]
    return designs / seconds, designs * side * side / seconds


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--budget", type=int, default=120)
    args = parser.parse_args()
    urdf_designs, urdf_poses = rate("generic", 22, 20)
    print(
        f"URDF path: {urdf_designs:.2f} designs/s of 484 poses "
        f"({urdf_poses:,.0f} pose evaluations/s)"
    )
    alone, _ = rate("analytic", 45, args.budget, jobs=1)
    designs, poses = rate("analytic", 45, args.budget)
    print(
        f"closed form: {designs:.1f} designs/s of 2,025 poses with 2 processes "
        f"({poses:,.0f} pose evaluations/s); 1 process {alone:.1f} designs/s "
        f"(ratio {designs / alone:.2f})"
    )
    print(f"designs_per_s={designs:.2f} pose_evals_per_s={poses:.0f}")


if __name__ == "__main__":
    main()
