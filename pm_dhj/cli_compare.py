"""``pm-dhj compare``: every Jacobian formulation at a pose or over a grid, in m and in mm."""
import numpy as np

from .commands import subcommand
from .dhj import global_conditioning_index
from .engines import default_selection, make_engine, require_reachable
from .formulations import FORMULATIONS, compare
from .pipeline import evaluate
from .units import length_scale, parse_pose, parse_range

INVARIANCE_RTOL = 1e-6
"""Relative m-vs-mm difference below which a formulation counts as unit-invariant (the optimal
characteristic length is found by a 1-D search, accurate to about 1e-8)."""


def add_parsers(sub):
    cmp_ = sub.add_parser("compare", help="conventional vs dimensionally homogeneous formulations, m vs mm")
    cmp_.add_argument("--model", default=None, help="bundled mechanism name or closed-loop URDF")
    cmp_.add_argument("--engine", choices=("generic", "analytic"), default="generic")
    cmp_.add_argument("--pose", default=None, help="one pose; without it a grid over --rx/--ry around the home")
    cmp_.add_argument("--rx", default="-30deg:30deg:7")
    cmp_.add_argument("--ry", default="-30deg:30deg:7")
    cmp_.add_argument("--y", default=None, help="default: the home pose's")
    cmp_.add_argument("--z", default=None, help="default: the home pose's")
    cmp_.add_argument("--selection", default=None)
    cmp_.add_argument("--json", action="store_true")


def _poses_si(args, home_si):
    if args.pose:
        given = parse_pose(args.pose)
        return np.array([[given.get(c, home_si[k] if c == "z" else 0.0)
                          for k, c in enumerate(("x", "y", "z", "rx", "ry", "rz"))]])
    rx, ry = parse_range(args.rx, "angle", "--rx"), parse_range(args.ry, "angle", "--ry")
    y = parse_range(args.y, "length", "--y") if args.y else home_si[[1]]
    z = parse_range(args.z, "length", "--z") if args.z else home_si[[2]]
    grid = np.array(np.meshgrid(y, z, rx, ry, indexing="ij")).reshape(4, -1).T
    poses = np.zeros((len(grid), 6))
    poses[:, [1, 2, 3, 4]] = grid
    return poses


def formulations_table(model, engine_kind, poses_si, selection=None, units=("m", "mm")):
    """Per unit: name -> cond array over the poses; plus the engines' selection and status."""
    out, status, used = {}, None, None
    for unit in units:
        engine = make_engine(engine_kind, unit, model)
        scale = length_scale(unit)
        used = selection or default_selection(engine)
        ev = evaluate(engine, poses_si * np.r_[[scale] * 3, [1.0] * 3], used)
        if len(poses_si) == 1:
            require_reachable(ev)
        radius = float(np.max(np.linalg.norm(ev.state.points[ev.reachable][0], axis=-1))) if ev.reachable.any() \
            else scale
        out[unit] = compare(ev, engine.motion, radius)
        status = ev.status
    return out, used, status


def summarize(table, status):
    """One row per formulation; medians over the regular poses (over all reachable ones where
    none is regular, so that a singular pose shows its ``inf``)."""
    ok = status == "ok"
    if not ok.any():
        ok = status != "unreachable"
    rows = []
    for name, spec in FORMULATIONS.items():
        m, mm = table["m"][name][ok], table["mm"][name][ok]
        both = np.isfinite(m) & np.isfinite(mm)
        rel = float(np.max(np.abs(mm[both] - m[both]) / m[both])) if both.any() else float("nan")
        rows.append({"formulation": name, "median_m": _median(m), "median_mm": _median(mm),
                     "gci_m": _gci(m), "gci_mm": _gci(mm), "max_rel_diff_mm_vs_m": rel,
                     "unit_invariant_measured": bool(rel <= INVARIANCE_RTOL) if np.isfinite(rel) else None,
                     "unit_invariant_expected": spec["unit_invariant"], "formula": spec["formula"],
                     "units": spec["units"], "invariant_to": spec["invariant_to"]})
    return rows


def _median(values):
    values = values[~np.isnan(values)]
    return float(np.median(values)) if values.size else float("nan")


def _gci(conds):
    with np.errstate(divide="ignore"):
        return global_conditioning_index(1.0 / conds)


@subcommand("compare")
def run_compare(args):
    home = make_engine(args.engine, "m", args.model).home_pose
    poses = _poses_si(args, np.asarray(home, float))
    table, selection, status = formulations_table(args.model, args.engine, poses, args.selection)
    rows = summarize(table, status)
    if args.json:
        from .cli import print_json

        print_json({"model": str(args.model or "2pus-2prs"), "engine": args.engine, "selection": selection,
                    "n_poses": len(poses), "n_ok": int((status == "ok").sum()), "formulations": rows})
        return
    what = "at the pose" if args.pose else f"over {len(poses)} poses ({int((status == 'ok').sum())} regular)"
    value = "cond" if args.pose else "median cond"
    print(f"{args.model or '2pus-2prs'} ({args.engine}), selection {selection}, {what}")
    print(f"{'formulation':18s} {value + ' (m)':>16s} {value + ' (mm)':>16s}  unit-invariant  formula")
    for r in rows:
        measured = r["unit_invariant_measured"]
        verdict = "n/a (singular)" if measured is None else "yes" if measured else \
            f"NO ({r['max_rel_diff_mm_vs_m']:.2g})"
        print(f"{r['formulation']:18s} {r['median_m']:16.6g} {r['median_mm']:16.6g}  {verdict:14s}  {r['formula']}")
