"""CLI, ``pm-dhj jacobian``: G, J_a, S, J_dh and the indices at one pose."""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING, Any, Mapping, Optional, Sequence, cast

import numpy as np
from numpy.typing import NDArray

from pm_dhj.cli.arm_options import (
    add_arm_options,
    arm_of,
    parse_q,
    reject_arm_options,
    reject_pm_options,
)
from pm_dhj.cli.options import (
    add_engine_options,
    add_json_option,
    add_limits_option,
    add_selection_option,
    add_unit_option,
    geometry_of,
    limits_of,
    task_of,
    xacro_args_of,
)
from pm_dhj.core.conventions import LENGTH_COORDS, POSE_COORDS, TWIST_NAMES
from pm_dhj.core.errors import InputError
from pm_dhj.core.units import (
    check_bare_length,
    check_bare_pose,
    length_scale,
    parse_pose,
    parse_quantity,
    pose_vector,
)
from pm_dhj.dhj.api import query, query_arm
from pm_dhj.differentiation import sensitivity
from pm_dhj.engines.protocol import JointSpaceModel, capabilities_of
from pm_dhj.formats.robots import is_serial_robot
from pm_dhj.io.jsonable import print_json
from pm_dhj.model.registry import make_engine

if TYPE_CHECKING:  # annotations only
    from pm_dhj.cli.parser import Subcommands
    from pm_dhj.engines.protocol import Engine


def add_parser(sub: Subcommands) -> None:
    p = sub.add_parser("jacobian", help="G, J_a, S, J_dh and indices at one pose")
    add_engine_options(p)
    add_unit_option(p)
    add_pose_option(p)
    add_arm_options(p)
    add_selection_option(p)
    add_limits_option(p)
    add_json_option(p)
    p.add_argument(
        "--near",
        default=None,
        metavar="POSE",
        help="with --q: a guess of the pose (as --pose); the forward closure returns the "
        "assembly nearest to it instead of the one the home's continues to",
    )
    p.add_argument(
        "--allow-singular",
        action="store_true",
        help="build an invalid selection anyway (e.g. the paper's printed S)",
    )
    p.add_argument(
        "--gradient",
        default=None,
        metavar="wrt=NAMES",
        help="exact first derivatives of the indices, e.g. wrt=y,rx,slider_1,JOINT.xyz[0] "
        "(pose coordinates, actuated joints, joint-origin components; per --unit length)",
    )
    p.set_defaults(func=run)


def add_pose_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--pose",
        default=None,
        help="PM pose (required for a PM), e.g. y=0,z=150mm,rx=20deg,ry=-30deg; bare numbers "
        "are SI (m, rad); a bare length beyond 100 model sizes (or under 1e-4 of one), or "
        "with --unit mm, is refused; unspecified coordinates are 0, "
        "dependent ones are solved",
    )


def engine_and_pose(
    args: argparse.Namespace,
) -> tuple[Engine, Optional[dict[str, float]]]:
    """The engine of ``--engine/--model/--unit`` and ``--pose`` as a dict in that unit (None
    where ``--q`` gives the actuated joint values instead)."""
    reject_arm_options(args, allow_q=True)
    if args.pose is None and getattr(args, "q", None) is None:
        raise InputError(
            "--pose or --q is required for a parallel manipulator (e.g. --pose z=150mm, or "
            "--q with one value per actuated joint)"
        )
    if args.pose is not None and getattr(args, "q", None) is not None:
        raise InputError("give --pose or --q, not both")
    engine = make_engine(
        args.engine,
        args.unit,
        args.model,
        xacro_args_of(args),
        task_of(args),
        **geometry_of(args),
    )
    if args.pose is None:
        return engine, None
    check_bare_pose(args.pose, engine.size, engine.length_unit, "--pose")
    given = parse_pose(args.pose)
    vector = pose_vector(given, args.unit)
    return engine, {c: vector[POSE_COORDS.index(c)] for c in given}


def parse_actuated(text: str, engine: Engine) -> NDArray[np.float64]:
    """``--q`` of a PM -> actuated joint values (f,) in the engine's unit (rad for revolute
    actuators, the length unit for prismatic ones; units allowed, e.g. ``10deg,150mm``).

    A bare length is in metres, and refused as in ``--pose``: far from the model's scale, or
    with ``--unit mm`` (where ``--json`` prints ``q`` in mm: written back bare, it read as
    metres)."""
    parts = [p for p in str(text).split(",") if p.strip()]
    names = list(engine.actuator_names)
    if len(parts) != engine.n_actuated:
        named = capabilities_of(engine).configurations  # a loaded model: its joints' names
        raise InputError(
            f"--q: {len(parts)} values given; {engine.source} has {engine.n_actuated} actuated "
            f"joints{': ' + ', '.join(names) if named else ''}"
        )
    lengths = engine.actuated_lengths
    unit = engine.length_unit
    scale = length_scale(unit)
    for p, n, length in zip(parts, names, lengths):
        if length:
            check_bare_length(f"--q {n}", p, engine.size, unit)
    return np.array(
        [
            parse_quantity(p, "length", f"--q {n}") * scale
            if length
            else parse_quantity(p, "angle", f"--q {n}")
            for p, n, length in zip(parts, names, lengths)
        ]
    )


def run(args: argparse.Namespace) -> None:
    if is_serial_robot(args.model):
        return run_arm(args)
    engine, pose = engine_and_pose(args)
    joint_space = capabilities_of(engine).joint_space
    if pose is not None and joint_space:
        raise InputError(
            f"--pose: {engine.source} declares motion joints (no pose coordinates): give --q "
            f"with one value per actuated joint "
            f"({', '.join(cast(JointSpaceModel, engine).actuated)})"
        )
    actuated = parse_actuated(args.q, engine) if pose is None else None
    near = getattr(args, "near", None)
    near_pose = None
    if near is not None:
        if pose is not None:
            raise InputError("--near goes with --q (it picks the forward closure's assembly)")
        given = parse_pose(near)
        vector = pose_vector(given, args.unit)
        near_pose = {c: vector[POSE_COORDS.index(c)] for c in given}
    result = query(
        engine,
        pose=pose,
        actuated=actuated,
        near=near_pose,
        selection=args.selection,
        allow_singular=args.allow_singular,
        limits=limits_of(args),
    )
    warning = mode_warning(result.assembly_mode) if pose is None and near is None else None
    if warning:
        print(f"pm-dhj: warning: {warning}", file=sys.stderr)
    joints = cast(JointSpaceModel, engine)  # its attributes read only where joint_space
    record = result.as_record(joints.joint_arm() if joint_space else engine)
    if joint_space:
        record.update(joints=list(joints.actuated), frame=joints.platform)
    gradient = getattr(args, "gradient", None)
    if gradient is not None:
        record.update(_gradient_record(engine, result.pose, gradient, args.selection))
    if args.json:
        print_json(record)
    else:
        print(format_joint_report(record) if joint_space else format_report(record))
        if gradient is not None:
            print(_gradient_text(record))


def _gradient_record(engine: Any, pose: Any, text: str, selection: Any) -> dict[str, Any]:
    """``--gradient wrt=...`` -> the JSON keys ``gradient`` ({index: {parameter: value}}) and
    ``gradient_reasons`` (why a derivative is null)."""
    if not str(text).startswith("wrt="):
        raise InputError(f"--gradient {text!r}: give wrt=NAME[,NAME...], e.g. wrt=y,rx")
    sv = sensitivity(engine, pose=pose, wrt=str(text)[4:], selection=selection)
    return {"gradient": sv.as_dict(), "gradient_reasons": dict(sv.reasons)}


def _gradient_text(record: dict[str, Any]) -> str:
    lines = ["gradient (per unit of each parameter):"]
    for index, values in record["gradient"].items():
        shown = ", ".join(
            f"d/d{k} = {'nan' if v is None else f'{v:.6g}'}" for k, v in values.items()
        )
        lines.append(f"  {index}: {shown}")
    for index, why in record["gradient_reasons"].items():
        lines.append(f"  ({index}: {why})")
    return "\n".join(lines)


def mode_warning(mode: Optional[Mapping[str, object]]) -> Optional[str]:
    """The warning of a forward closure (``--q`` without ``--near``) whose assembly mode is
    not known to be the home's: it crossed a singularity, or the home is at one (then the
    closure may take either side); None otherwise."""
    if mode is None:
        return None
    if not mode["same_as_home"]:
        return (
            "the forward closure crossed a singularity on its way from the home: it returns "
            "a pose in another assembly mode than the home's; other poses have these actuator "
            "values: give --near POSE to choose the assembly"
        )
    if _map(mode, "home")["direct"] == 0:
        return (
            "the home is at a direct singularity, where assembly modes meet: the forward "
            "closure returns one of them (direct sign "
            f"{_sign(mode['direct'])}); other poses have these actuator values: give "
            "--near POSE to choose the assembly"
        )
    return None


def format_joint_report(r: Mapping[str, object]) -> str:
    """Human-readable text of a joint-space model's record (``motion: joints``)."""
    u = r["unit"]
    return "\n".join(
        [
            f"model: {r['model']} ({r['engine']} engine), motion joints, lengths in {u}",
            "q: "
            + ", ".join(
                f"{n}={v:.6g} {qu}"
                for n, v, qu in zip(_seq(r, "joints"), _seq(r, "q"), _seq(r, "q_units"))
            ),
            "platform pose: "
            + ", ".join(
                f"{k}={v:.6g}{u if k in LENGTH_COORDS else 'rad'}"
                for k, v in _map(r, "pose").items()
            ),
            f"selection: {r['selection']}",
            _matrix_text(
                f"J (twist v, w of {r['frame']}'s origin, world axes, per actuator rate)",
                r["Ja"],
                list(TWIST_NAMES),
            ),
            _matrix_text("J_dh = S V_p J", r["Jdh"]),
            f"cond(J_dh) = {r['cond_Jdh']:.6g}   (unit-free); LCI {r['lci_Jdh']:.6g}",
            "singular values of J_dh: "
            + ", ".join(f"{v:.6g}" for v in _seq(r, "singular_values_Jdh")),
            f"status: {r['status']}" + (f" ({r['problem']})" if r["problem"] else ""),
        ]
    )


def run_arm(args: argparse.Namespace) -> None:
    """``jacobian --model erd:NAME --q ...``: the same record as a PM's, with ``cond(J)``."""
    reject_pm_options(args, "pose", "xacro_arg", "ra", "rb", "l", "h", "allow_singular")
    arm = arm_of(args, args.unit)
    record = query_arm(arm, parse_q(args.q, arm), args.selection)
    if args.json:
        print_json(record)
    else:
        print(format_arm_report(record))


def format_arm_report(r: Mapping[str, object]) -> str:
    """Human-readable text of a :func:`~pm_dhj.dhj.arm.query_arm` record."""
    u, by_unit = r["unit"], _map(r, "cond_J_by_unit")
    return "\n".join(
        [
            f"robot: {r['model']} (example-robot-data), frame {r['frame']}, lengths in {u}",
            "q: " + ", ".join(f"{n}={v:.6g}" for n, v in zip(_seq(r, "joints"), _seq(r, "q"))),
            "points (frame axes): "
            + "; ".join(
                f"{n}={_triple(p)}"
                for n, p in zip(_seq(r, "point_names"), _seq(r, "points_in_frame"))
            ),
            f"selection: {r['selection']}",
            _matrix_text(
                "J (twist v, w of the frame origin, world axes)", r["J"], list(TWIST_NAMES)
            ),
            _matrix_text("J_dh = S V_p J", r["Jdh"]),
            f"cond(J)    = {by_unit['m']:.6g} in m, {by_unit['mm']:.6g} in mm   (unit-dependent)",
            f"cond(J_dh) = {r['cond_Jdh']:.6g}   (unit-free); LCI {r['lci_Jdh']:.6g}",
            f"status: {r['status']}" + (f" ({r['problem']})" if r["problem"] else ""),
        ]
    )


def _seq(record: Mapping[str, object], key: str) -> Sequence[object]:
    """``record[key]``, a list or array of the record (as :meth:`PoseJacobians.as_record`
    writes it)."""
    return cast("Sequence[object]", record[key])


def _map(record: Mapping[str, object], key: str) -> Mapping[str, float]:
    """``record[key]``, a dict of the record (``pose``, ``cond_J_by_unit``, ``home``)."""
    return cast("Mapping[str, float]", record[key])


def _triple(values):
    return "(" + ", ".join(f"{v:.6g}" for v in values) + ")"


def _matrix_text(name, mat, row_names=None):
    mat = np.atleast_2d(mat)
    lines = [f"{name} ({mat.shape[0]}x{mat.shape[1]}):"]
    for i, row in enumerate(mat):
        label = f"{row_names[i]:>5} " if row_names else "  "
        lines.append(label + " ".join(f"{v:12.6g}" for v in row))
    return "\n".join(lines)


def _inverse_form_lines(r):
    """The redundant-actuation lines: ``form: inverse`` and ``J_dh^-1``."""
    if r["form"] != "inverse":
        return []
    lines = [
        f"form: inverse ({len(r['q'])} actuators, {len(r['Jdh'])} DoF: the index is "
        "cond(J_dh^-1) = cond(J_dh))"
    ]
    if r["Jdh_inverse"] is not None:
        lines.append(_matrix_text("J_dh^-1 = G_a^T T (S V_p T)^-1", r["Jdh_inverse"]))
    return lines


def format_report(r: Mapping[str, object]) -> str:
    """Human-readable text of a :meth:`PoseJacobians.as_record` dict."""
    u = r["unit"]
    tiny = 1e-12 * max(
        abs(v) for v in _map(r, "pose").values()
    )  # round-off of solved dependent coordinates

    def shown(name, value):
        unit = u if name in LENGTH_COORDS else "rad"
        return f"{name}={value if abs(value) > tiny else 0.0:.6g}{unit}"

    return "\n".join(
        [
            f"model: {r['model']} ({r['engine']} engine), motion {r['motion']}, lengths in {u}",
            "pose: " + ", ".join(shown(k, v) for k, v in _map(r, "pose").items()),
            "q: "
            + ", ".join(f"{v:.6g} {q_unit}" for v, q_unit in zip(_seq(r, "q"), _seq(r, "q_units"))),
            f"selection: {r['selection']}",
            _matrix_text(
                "G^T (rows: actuation, then constraint; columns v, w at the platform centre)",
                r["GT"],
            ),
            _matrix_text("J_a", r["Ja"], list(TWIST_NAMES)),
            _matrix_text("S", r["S"]),
            _matrix_text("J_dh = S V_p J_a", r["Jdh"]),
            *_inverse_form_lines(r),
            f"G^T from: {r['G_source']}",
            f"cond(G)    = {r['cond_G']:.6g}   (depends on the length unit)",
            f"cond(J_dh) = {r['cond_Jdh']:.6g}   (unit-free); Frobenius {r['cond_fro_Jdh']:.6g}, "
            f"LCI {r['lci_Jdh']:.6g}",
            "singular values of J_dh: "
            + ", ".join(f"{v:.6g}" for v in _seq(r, "singular_values_Jdh")),
            *_transmission_lines(r),
            *_mode_lines(r),
            f"status: {r['status']}" + (f" ({r['problem']})" if r["problem"] else ""),
        ]
    )


def _mode_lines(r):
    """The assembly mode line (URDF engine): the branch signs against the home's."""
    mode = r.get("assembly_mode")
    if mode is None:
        return []

    def signs(values, direct):
        limbs = " ".join("+" if s > 0 else "-" if s < 0 else "0" for s in values)
        return f"limbs [{limbs}]" + ("" if direct is None else f", direct {_sign(direct)}")

    verdict = "the home's" if mode["same_as_home"] else "NOT the home's"
    home = mode["home"]
    return [
        f"assembly mode: {signs(mode['signs'], mode['direct'])} ({verdict}: "
        f"{signs(home['signs'], home['direct'])})"
    ]


def _sign(value):
    return "+" if value > 0 else "-" if value < 0 else "0"


def _indices_text(values):
    return ", ".join("undefined" if v is None else f"{v:.6g}" for v in values)


def _transmission_lines(r):
    """ITI, OTI, LTI and the singularity class (or why they are not defined)."""
    if r.get("iti") is None:
        return [f"transmission indices: not defined ({r.get('transmission_problem', '')})"]
    lti = "undefined" if r["lti"] is None else f"{r['lti']:.6g}"
    lines = [
        f"ITI (input transmission, per actuator)  = {_indices_text(r['iti'])}",
        f"OTI (output transmission, per actuator) = {_indices_text(r['oti'])}",
        f"LTI = {lti}   (unit-free, 0..1); singularity: {r['singularity']}",
    ]
    if r.get("transmission_problem"):
        lines.append(f"transmission: {r['transmission_problem']}")
    return lines
