"""Subcommands about models: ``model`` (generate a URDF) and ``info`` (describe one)."""
from pathlib import Path

import numpy as np
import pinocchio as pin

from .commands import subcommand
from .cli import add_geometry_options
from .engines import ANALYTIC, geometry_values
from .generator import MECHANISMS
from .closure import constraint_residual
from .loader import load


def add_parsers(sub):
    gen = sub.add_parser("model", help="generate a bundled mechanism's closed-loop URDF")
    gen.add_argument("mechanism", choices=tuple(MECHANISMS))
    add_geometry_options(gen)
    gen.add_argument("-o", "--output", required=True, help="URDF file to write")
    info = sub.add_parser("info", help="links, joints, loops, actuation, motion and mobility of a URDF")
    info.add_argument("path")
    info.add_argument("--unit", choices=("m", "mm"), default="m")
    info.add_argument("--json", action="store_true")


@subcommand("model")
def run_model(args):
    generate = MECHANISMS[args.mechanism][0]
    values = geometry_values(ANALYTIC[args.mechanism], args.mechanism, ra=args.ra, rb=args.rb, l=args.l, h=args.h)
    text = generate(**values)
    Path(args.output).parent.mkdir(parents=True, exist_ok=True)
    Path(args.output).write_text(text)
    shown = ", ".join(f"{k}={v:g} m" for k, v in values.items()) or "default geometry"
    print(f"wrote {args.output} ({args.mechanism}, {shown})")


def describe(clm):
    """A dict describing a loaded model (what ``pm-dhj info`` prints)."""
    model = clm.model
    locked = locked_mobility(clm, clm.q_home)
    return {
        "file": str(clm.path), "name": clm.name, "unit": clm.length_unit,
        "links": [f.name for f in model.frames if f.type == pin.FrameType.BODY],
        "joints": [{"name": model.names[j], "type": model.joints[j].shortname().replace("JointModel", ""),
                    "nq": model.joints[j].nq, "nv": model.joints[j].nv} for j in range(1, model.njoints)],
        "loops": [{"name": lp.name, "type": lp.kind, "frames": list(lp.frames)} for lp in clm.loops],
        "actuated": list(clm.actuated),
        "platform": clm.platform,
        "motion": clm.motion.name if clm.motion else None,
        "points": list(clm.point_names),
        "nv": model.nv,
        "constraint_rows": clm.n_constraint_rows,
        "mobility": clm.mobility,
        "mobility_with_actuators_locked": locked,
        "mobility_check": _mobility_verdict(clm, locked),
        "home_pose": clm.home_pose,
        "warnings": list(clm.warnings),
    }


def locked_mobility(clm, q):
    """DoF left at ``q`` when the actuated joints are locked: 0 for a well-actuated mechanism
    away from singularities; > 0 at a parallel (type II) singularity or with idle joints."""
    data, cdatas = clm.new_data()
    _, jac = constraint_residual(clm, data, cdatas, q)
    selector = np.zeros((clm.n_actuated, clm.model.nv))
    selector[np.arange(clm.n_actuated), clm.actuated_idx_v] = 1.0
    full = np.vstack([jac, selector])
    sv = np.linalg.svd(full, compute_uv=False)
    return clm.model.nv - int(np.sum(sv > 1e-9 * sv[0]))


def _mobility_verdict(clm, locked):
    if clm.motion is not None:
        verdict = f"ok: mobility {clm.mobility} = {clm.motion.dof} DoF of {clm.motion.name}"
        if locked:
            verdict += (f"; the home configuration is a parallel singularity ({locked} DoF remain with the "
                        "actuators locked)")
        return verdict
    verdict = f"mobility {clm.mobility} with {clm.n_actuated} actuated joints"
    if locked:
        verdict += f"; {locked} DoF remain with the actuators locked (idle or unactuated motion)"
    return verdict


@subcommand("info")
def run_info(args):
    info = describe(load(args.path, length_unit=args.unit))
    if args.json:
        from .cli import print_json

        print_json(info)
        return
    print(f"{info['file']}: robot {info['name']!r}, lengths in {info['unit']}")
    print(f"links ({len(info['links'])}): {', '.join(info['links'])}")
    print(f"joints ({len(info['joints'])}, nv={info['nv']}): "
          + ", ".join(f"{j['name']} [{j['type']}]" for j in info["joints"]))
    for lp in info["loops"]:
        print(f"loop {lp['name']}: {lp['type']} between {lp['frames'][0]} and {lp['frames'][1]}")
    print(f"actuated: {', '.join(info['actuated'])}")
    if info["platform"]:
        print(f"platform: {info['platform']}, motion {info['motion']}, points {', '.join(info['points'])}")
    print(f"mobility: {info['mobility_check']} (nv {info['nv']} - rank of {info['constraint_rows']} "
          f"loop-constraint rows at the closed home configuration)")
    for w in info["warnings"]:
        print(f"warning: {w}")
