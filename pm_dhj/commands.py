"""What each ``pm-dhj`` subcommand does (argument parsing lives in :mod:`pm_dhj.cli`)."""
import sys
from dataclasses import asdict

import numpy as np

from .engines import default_selection, make_engine, pose_vector, require_reachable
from .errors import SelectionError, UnreachablePoseError
from .motion import TWIST_NAMES
from .pipeline import evaluate
from .selection import candidate_rows, selection_candidates, square_selections
from .units import POSE_COORDS, parse_pose

_RUNNERS = {}


def subcommand(name):
    def register(func):
        _RUNNERS[name] = func
        return func
    return register


def add_subcommands(sub):
    """Hook for subcommands defined outside :mod:`pm_dhj.cli` (model, info, sweep, show)."""
    from . import cli_compare, cli_extra, cli_optimize, cli_sweep, cli_view

    for module in (cli_extra, cli_sweep, cli_view, cli_compare, cli_optimize):
        module.add_parsers(sub)


def run(args):
    return _RUNNERS[args.command](args) or 0


def _engine_and_pose(args):
    engine = make_engine(args.engine, args.unit, args.model, args.ra, args.rb, args.l, args.h)
    given = parse_pose(args.pose)
    return engine, pose_vector(given, args.unit), tuple(given)


def check_dependent_coordinates(engine, pose, solved, given):
    """A dependent coordinate the user set must equal the value the loops force."""
    for c in engine.motion.dependent_coords:
        k = POSE_COORDS.index(c)
        tol = 1e-8 * (1.0 if k >= 3 else engine.size)
        if c in given and abs(solved[k] - pose[k]) > tol:
            raise UnreachablePoseError(
                f"pose: {c} is dependent for motion {engine.motion.name}; the loops force {c}={solved[k]:.12g}, "
                f"not {pose[k]:.12g} (leave it out)", pose=pose)


def jacobian_report(engine, pose, selection, unit, allow_singular=False, given=()):
    """Everything ``pm-dhj jacobian --json`` prints, as a dict (lengths in ``unit``)."""
    ev = evaluate(engine, pose[None], selection, allow_singular=allow_singular)
    require_reachable(ev)
    check_dependent_coordinates(engine, pose, ev.state.pose[0], given)
    if ev.status[0] == "invalid-selection":
        raise SelectionError(f"selection {selection!r} at this pose: {ev.problems[0]}")
    report = asdict(ev.at(0))
    report.update(engine="generic" if hasattr(engine, "constraint_models") else "analytic",
                  model=getattr(engine, "name", ""), unit=unit, motion=engine.motion.name,
                  pose=dict(zip(POSE_COORDS, report["pose"])))
    return report


@subcommand("jacobian")
def run_jacobian(args):
    engine, pose, given = _engine_and_pose(args)
    report = jacobian_report(engine, pose, args.selection or default_selection(engine), args.unit,
                             args.allow_singular, given)
    if args.json:
        from .cli import print_json

        print_json(report)
    else:
        print(format_jacobian_report(report))


def _matrix_text(name, mat, row_names=None):
    mat = np.atleast_2d(mat)
    lines = [f"{name} ({mat.shape[0]}x{mat.shape[1]}):"]
    for i, row in enumerate(mat):
        label = f"{row_names[i]:>5} " if row_names else "  "
        lines.append(label + " ".join(f"{v:12.6g}" for v in row))
    return "\n".join(lines)


def format_jacobian_report(r):
    """Human-readable text of :func:`jacobian_report`."""
    u = r["unit"]
    tiny = 1e-12 * max(abs(v) for v in r["pose"].values())  # round-off of solved dependent coordinates

    def shown(name, value):
        return f"{name}={value if abs(value) > tiny else 0.0:.6g}{u if name in ('x', 'y', 'z') else 'rad'}"

    pose = ", ".join(shown(k, v) for k, v in r["pose"].items())
    parts = [
        f"model: {r['model']} ({r['engine']} engine), motion {r['motion']}, lengths in {u}",
        f"pose: {pose}",
        "q: " + ", ".join(f"{v:.6g}" for v in r["q"]) + f" {u}",
        f"selection: {r['selection']}",
        _matrix_text("G^T (rows: actuation, then constraint; columns v, w at the platform centre)", r["GT"]),
        _matrix_text("J_a", r["Ja"], list(TWIST_NAMES)),
        _matrix_text("S", r["S"]),
        _matrix_text("J_dh = S V_p J_a", r["Jdh"]),
        f"cond(G)    = {r['cond_G']:.6g}   (depends on the length unit)",
        f"cond(J_dh) = {r['cond_Jdh']:.6g}   (unit-free); Frobenius {r['cond_fro_Jdh']:.6g}, "
        f"LCI {r['lci_Jdh']:.6g}",
        "singular values of J_dh: " + ", ".join(f"{v:.6g}" for v in r["singular_values_Jdh"]),
        f"status: {r['status']}" + (f" ({r['problem']})" if r["problem"] else ""),
    ]
    return "\n".join(parts)


@subcommand("selections")
def run_selections(args):
    engine, pose, given = _engine_and_pose(args)
    ev = evaluate(engine, pose[None], default_selection(engine), allow_singular=True)
    require_reachable(ev)
    check_dependent_coordinates(engine, pose, ev.state.pose[0], given)
    points, ja = ev.state.points[0], ev.Ja[0]
    rows = [text for text, _ in candidate_rows(points, engine.motion)]
    cands, note = selection_candidates(points, engine.motion)
    selections = square_selections(points, engine.motion, None if ev.singular[0] else ja, cands)
    total = len(selections)
    if args.top:
        selections = selections[: args.top]
    if args.json:
        from .cli import print_json

        print_json({"pose": dict(zip(POSE_COORDS, ev.state.pose[0])), "unit": args.unit, "rows": rows, "note": note,
                    "selections": [{k: v for k, v in s.items() if k != "rows"} for s in selections]})
        return
    print(f"valid rows ({len(rows)}): " + "; ".join(rows))
    if note:
        print(note)
    shown = f", best {len(selections)} by cond(J_dh)" if len(selections) < total else ""
    print(f"valid square selections: {total}{shown}" + (" (pose is singular: no cond)" if ev.singular[0] else ""))
    for s in selections:
        cond = f"{s['cond_Jdh']:12.6g}" if "cond_Jdh" in s else ""
        print(f"{cond}  {s['selection']}")
    sys.stdout.flush()
