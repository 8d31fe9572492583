"""Design evaluations per second of a 3-parameter differential evolution of the 2PUS-2PRS.

Closed form over the paper's rotational workspace sampled with 2,025 poses (45 x 45, y 10 mm,
z 150 mm), and the URDF path (each design generated, loaded and swept) over 500 poses.
Targets: >= 30 designs/s on the closed form, >= 1 design/s on the URDF path (2 cores: two worker
processes, ``jobs=2``; one process measured in the same run as the baseline).

Gradient-based synthesis against DE (issue 32, item 4): ``l`` of the 2PUS-2PRS over 300..700 mm,
a 3 x 3 rx/ry grid: the brute-force optimum (a 1 mm grid over l, refined to 0.01 mm), DE at its
default budget (200, seed 0) and ``method="gradient"`` (one start; seeds 0..4, m, and seed 0 in
mm), their
index evaluations (a design over the grid = 1; a gradient = ``gradient_cost``, and again with
the gradient's cost measured here against the plain evaluation of the grid on the same URDF).
Last line: ``designs_per_s=<float> pose_evals_per_s=<float> de_over_gradient=<float>``
(closed form, 2 processes; DE's evaluations / the gradient search's index evaluations);
``--gradient-only`` skips the throughput and prints ``de_over_gradient=<float>`` only.
"""

import argparse
import statistics
import tempfile
import time

import numpy as np

from pm_dhj.core.conventions import scale_poses
from pm_dhj.dhj.evaluate import evaluate
from pm_dhj.differentiation import sensitivities
from pm_dhj.study.grid import Grid
from pm_dhj.study.optimize import (
    DesignProblem,
    design_engine,
    evaluate_design,
    gradient_design,
    optimize_design,
)

SEEDS = (0, 1, 2, 3, 4)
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


def brute_force(problem, low, high):
    """The best l of a 1 mm grid over [low, high], refined by a 0.01 mm grid around it."""
    with tempfile.TemporaryDirectory() as folder:
        def best(values):
            scores = [evaluate_design(problem, [v], "m", folder)[0] for v in values]
            k = int(np.argmax(scores))
            return float(values[k]), float(scores[k])

        coarse, _ = best(np.linspace(low, high, int(round((high - low) / 1e-3)) + 1))
        return best(np.linspace(max(low, coarse - 1e-3), min(high, coarse + 1e-3), 201))


def measured_gradient_cost(problem, l, repeat=5):
    """Median over ``repeat`` of (time of the workspace gradient / time of the plain
    evaluation), both over the grid on the design's URDF (as bench_sensitivity, interleaved)."""
    generic = DesignProblem(problem.mechanism, problem.bounds, problem.grid, engine="generic")
    poses = scale_poses(problem.grid.poses().reshape(-1, 6), 1.0)
    ratios = []
    with tempfile.TemporaryDirectory() as folder:
        engine = design_engine(generic, {"l": l}, "m", folder)
        evaluate(engine, poses), sensitivities(engine, poses, ["l"], indices=["lci_Jdh"])
        for _ in range(repeat):
            start = time.perf_counter()
            evaluate(engine, poses)
            plain = time.perf_counter() - start
            start = time.perf_counter()
            sensitivities(engine, poses, ["l"], indices=["lci_Jdh"])
            ratios.append((time.perf_counter() - start) / plain)
    return statistics.median(ratios)


def gradient_against_de():
    """The numbers of the module docstring's second part; returns DE / gradient counts."""
    axis = np.radians(np.linspace(-30, 30, 3))
    grid = Grid(y=np.array([0.0]), z=np.array([0.15]), rx=axis, ry=axis)
    problem = DesignProblem("2pus-2prs", {"l": (0.3, 0.7)}, grid)
    l_ref, gci_ref = brute_force(problem, 0.3, 0.7)
    print(f"brute force: l={l_ref * 1e3:.2f} mm, GCI {gci_ref:.10f}")
    de = optimize_design(problem, units="m", budget=200, seed=0, progress=False)
    best, history = de.best["m"], de.history["m"]
    reached, top = None, (-np.inf, None)
    for k, (params, objective, _status, _scores) in enumerate(history):
        top = max(top, (objective, params["l"]), key=lambda t: t[0])
        if reached is None and abs(top[1] - l_ref) <= 1e-3 and gci_ref - top[0] <= 1e-6:
            reached = k + 1
    print(f"DE (budget 200, seed 0): l={best['params']['l'] * 1e3:.4f} mm, GCI "
          f"{best['objective']:.10f}, {best['evaluations']} index evaluations (its best first "
          f"within 1 mm and 1e-6 of the brute force after {reached})")
    result = gradient_design(problem, units=("m", "mm"), seed=0, progress=False)
    cost = measured_gradient_cost(problem, result.best["m"]["params"]["l"])
    for unit in result.units:
        best = result.best[unit]
        designs, grads = len(result.history[unit]), result.gradient_evaluations[unit]
        print(f"gradient [{unit}]: l={best['params']['l'] * 1e3:.4f} mm, GCI "
              f"{best['objective']:.10f}, {result.index_evaluations[unit]:g} index evaluations "
              f"({designs} designs + {grads} gradients; {designs + grads * cost:.1f} with the "
              f"gradient's cost measured here, {cost:.2f} evaluations)")
    counts = []
    for seed in SEEDS:  # the start, and so the count, depends on the seed
        run = result if seed == 0 else gradient_design(problem, units="m", seed=seed,
                                                       progress=False)
        measured = len(run.history["m"]) + run.gradient_evaluations["m"] * cost
        counts.append(max(run.index_evaluations["m"], measured))
        print(f"  seed {seed}: l={run.best['m']['params']['l'] * 1e3:.4f} mm, "
              f"{counts[-1]:g} index evaluations")
    ratio = de.best["m"]["evaluations"] / float(np.mean(counts))
    print(f"DE / gradient index evaluations: {ratio:.2f} (seeds {SEEDS[0]}..{SEEDS[-1]}, mean of "
          f"the larger gradient count; seed 0 alone "
          f"{de.best['m']['evaluations'] / counts[0]:.2f})")
    return ratio


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--budget", type=int, default=120)
    parser.add_argument("--gradient-only", action="store_true")
    args = parser.parse_args()
    ratio = gradient_against_de()
    if args.gradient_only:
        print(f"de_over_gradient={ratio:.2f}")
        return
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
    print(f"designs_per_s={designs:.2f} pose_evals_per_s={poses:.0f} de_over_gradient={ratio:.2f}")


if __name__ == "__main__":
    main()
