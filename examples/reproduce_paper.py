"""Reproduce the paper's study: cond(G) in mm and m, cond(J_dh), over Table 1's workspace.

Run: python examples/reproduce_paper.py [--out DIR] [--coarse]
Writes the CSV, summary.json, PNG maps and report.md into DIR (default ./paper_out).
"""

import argparse

import numpy as np

import pm_dhj
from pm_dhj.reports.sweep_report import write_outputs


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default="paper_out")
    parser.add_argument(
        "--coarse", action="store_true", help="21 x 21 x 2 grid instead of 101 x 101 x 3"
    )
    args = parser.parse_args(argv)
    grid = pm_dhj.Grid()
    if args.coarse:
        grid = pm_dhj.Grid(
            z=np.array([0.1, 0.2]),
            rx=np.radians(np.linspace(-50, 50, 21)),
            ry=np.radians(np.linspace(-50, 50, 21)),
        )
    result = pm_dhj.sweep(grid=grid, units=("m", "mm"), study_selections=True)
    summary = write_outputs(result, args.out)
    ui = summary["unit_invariance"]
    print(f"cond(J_dh) mm vs m: max rel diff {ui['cond_Jdh_max_rel_diff_mm_vs_m']:.2e}")
    print(
        f"cond(G) mm/m ratio: {ui['cond_G_ratio_mm_over_m']['min']:.3g} .. "
        f"{ui['cond_G_ratio_mm_over_m']['max']:.3g}"
    )
    sel = summary["selection_study"]
    print(
        f"{sel['n_valid_selections']} valid selections, GCI {sel['gci']['min']:.3g} .. "
        f"{sel['gci']['max']:.3g}; "
        f"'same result' claim holds: {sel['same_result_claim_holds']}"
    )
    print(f"outputs in {args.out}: {', '.join(summary['files'])}")
    return summary


if __name__ == "__main__":
    main()
