"""CLI, shared options: the parser class and every option more than one subcommand takes."""

from __future__ import annotations

import argparse
from typing import Optional, Sequence, TypedDict

import numpy as np
from numpy.typing import NDArray

from pm_dhj.cli.parser import Parser  # noqa: F401  (the parser class, re-exported)
from pm_dhj.core.errors import InputError
from pm_dhj.core.units import LENGTH_SCALE, parse_range
from pm_dhj.model.registry import (
    DEFAULT_MECHANISM,
    ENGINE_KINDS,
    MECHANISMS,
    BundledMechanism,
)
from pm_dhj.study.grid import Grid

MODEL_HELP = (
    f"closed-loop URDF or xacro, or a bundled mechanism ({', '.join(MECHANISMS)}); "
    f"default {DEFAULT_MECHANISM}"
)


def add_engine_options(parser: argparse.ArgumentParser, geometry: bool = True) -> None:
    """``--engine``, ``--model`` and (closed forms only) ``--ra/--rb/--l/--h``."""
    parser.add_argument(
        "--engine",
        choices=ENGINE_KINDS,
        default="generic",
        help="generic: the URDF through Pinocchio (default); analytic: the closed form of "
        "a bundled mechanism",
    )
    parser.add_argument("--model", default=None, help=MODEL_HELP)
    add_xacro_option(parser)
    if geometry:
        add_geometry_options(parser, "analytic engine: ")


def add_xacro_option(parser: argparse.ArgumentParser) -> None:
    """``--xacro-arg`` and ``--task``: what completes a model file."""
    parser.add_argument(
        "--task",
        default=None,
        metavar="FILE",
        help="task file (YAML: platform, motion, points, selection, actuated, locked, "
        "fixed_base, home_q, closure_tolerance) for a model that lacks them, instead of "
        "<stem>.pm.yaml beside it",
    )
    parser.add_argument(
        "--xacro-arg",
        action="append",
        default=[],
        metavar="NAME:=VALUE",
        help="set an <xacro:arg> of a .xacro model (repeatable)",
    )


def task_of(args: argparse.Namespace) -> Optional[str]:
    """``--task FILE`` (None where not given or not an option of the command)."""
    return getattr(args, "task", None)


def xacro_args_of(args: argparse.Namespace) -> dict[str, str]:
    """``--xacro-arg NAME:=VALUE`` options as a dict (an InputError names a malformed one)."""
    out = {}
    for item in getattr(args, "xacro_arg", None) or []:
        name, sep, value = item.partition(":=")
        if not sep or not name.strip():
            raise InputError(f"--xacro-arg {item!r}: write NAME:=VALUE, e.g. ra:=0.25")
        out[name.strip()] = value
    return out


LEGACY_GEOMETRY = {
    "ra": "platform radius (e.g. 200mm)",
    "rb": "base radius (e.g. 450mm)",
    "l": "rod length (e.g. 687mm)",
    "h": "crank length of 2rus-2rrs (e.g. 200mm)",
}
"""The old geometry flags: aliases of ``--set NAME=VALUE`` where the mechanism has NAME."""


def add_geometry_options(
    parser: argparse.ArgumentParser, prefix: str = "", entry: Optional[BundledMechanism] = None
) -> None:
    """``--set NAME=VALUE`` (repeatable) and the old ``--ra/--rb/--l/--h`` (values with units,
    SI if bare). With ``entry`` (one mechanism's parser) only its parameters are listed and an
    old flag it lacks is hidden (it still parses, to be refused by name)."""
    names = entry.parameter_names if entry is not None else ()
    add_set_option(parser, prefix, names)
    for name, what in LEGACY_GEOMETRY.items():
        shown = entry is None or name in names
        parser.add_argument(
            f"--{name}",
            default=None,
            help=f"{prefix}{what}; the same as --set {name}=VALUE" if shown else argparse.SUPPRESS,
        )


def add_set_option(
    parser: argparse.ArgumentParser, prefix: str = "", names: Sequence[str] = ()
) -> None:
    """``--set NAME=VALUE`` (repeatable): a design parameter of a bundled mechanism (``names``:
    the one mechanism's, listed in the help)."""
    listed = f": {', '.join(names)}" if names else " (pm-dhj info NAME lists them)"
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help=f"{prefix}set a design parameter of the bundled mechanism (repeatable; e.g. "
        f"l=480mm, beta_b=15deg, bare numbers SI){listed}",
    )


def design_epilog(entry: BundledMechanism) -> str:
    """The table of ``entry``'s design parameters for its ``--help``."""
    width = max(len(p.name) for p in entry.parameters)
    lines = [
        f"design parameters of {entry.name} (--set NAME=VALUE; lengths as 480mm or SI 0.48, "
        "angles as 30deg or rad):"
    ]
    for p in entry.parameters:
        lines.append(f"  {p.name:{width}s}  {p.unit:6s}  default {p.shown():12s}  {p.meaning}")
    return "\n".join(lines)


def design_texts(args: argparse.Namespace, legacy: bool = True) -> Optional[dict[str, str]]:
    """``--set NAME=VALUE`` options (and, with ``legacy``, the old ``--ra/--rb/--l/--h``) as one
    mapping name -> text (None where none is given); a malformed item or a name given twice is
    an InputError."""
    out: dict[str, str] = {}
    for item in getattr(args, "set", None) or []:
        name, sep, value = str(item).partition("=")
        name = name.strip()
        if not sep or not name or not value.strip():
            raise InputError(f"--set {item!r}: write NAME=VALUE, e.g. l=480mm")
        if name in out:
            raise InputError(f"--set {name}: given twice")
        out[name] = value.strip()
    for name in LEGACY_GEOMETRY if legacy else ():
        text = getattr(args, name, None)
        if text is None:
            continue
        if name in out:
            raise InputError(f"--{name} and --set {name}=...: give it once")
        out[name] = text
    return out or None


def add_unit_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--unit",
        choices=tuple(LENGTH_SCALE),
        default="m",
        help="length unit of the model, the inputs and every output (default m)",
    )


def add_units_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--units",
        default="m,mm",
        help="comma-separated length units to run the study in (default m,mm)",
    )


def add_selection_option(parser: argparse.ArgumentParser, extra: str = "") -> None:
    parser.add_argument(
        "--selection",
        default=None,
        help="extended selection spec, e.g. 'y@(1,3); z@1; z@2; z@3' (default: the "
        "model's)" + extra,
    )


def add_limits_option(parser: argparse.ArgumentParser, default: str = "on") -> None:
    parser.add_argument(
        "--limits",
        choices=("on", "off"),
        default=default,
        help="joint limits: on = a pose outside a URDF <limit> (revolute, prismatic) or a "
        f"<pm:cone> gets the status 'limit'; off = ignored (default {default})",
    )


def limits_of(args: argparse.Namespace) -> bool:
    """``--limits`` as a bool (True where it is not an option of the command)."""
    return getattr(args, "limits", "on") == "on"


def add_json_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of text")


def add_progress_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")


def add_grid_options(
    parser: argparse.ArgumentParser,
    rx: Optional[str],
    ry: Optional[str],
    y: Optional[str],
    z: Optional[str],
    own_default: bool = False,
) -> None:
    """``--x/--y/--z/--rx/--ry/--rz`` of a required workspace. ``rx``/``ry`` are the default
    ranges where the model's motion drives that angle (else its home value); ``y``/``z`` the
    defaults of those coordinates (``None``: the model's home value); ``--x`` and ``--rz``
    default to the home value. With ``own_default``, those defaults apply once some workspace
    flag is given: without any, the workspace is the model's own default grid
    (:func:`grid_from_args` with ``default=``)."""
    home = "default: the model's home value"
    own = "; without any workspace flag: the mechanism's own grid" if own_default else ""
    for angle, span in (("rx", rx), ("ry", ry)):
        parser.add_argument(
            f"--{angle}",
            default=None,
            help=f"{angle} range start:stop:count or a value (default {span} where the "
            f"motion drives {angle}, else the home value{own})",
        )
    parser.set_defaults(angle_defaults={"rx": rx, "ry": ry})
    if own_default:
        parser.set_defaults(coord_defaults={"y": y, "z": z})
    for name, default in (("x", None), ("y", y), ("z", z), ("rz", None)):
        text = f"{name} range or value (default {default}{own})" if default else f"{name}: {home}"
        parser.add_argument(
            f"--{name}", default=None if own_default else default, help=text + own * (not default)
        )


GRID_COORDS = ("x", "y", "z", "rx", "ry", "rz")


def grid_from_args(
    args: argparse.Namespace,
    home: Optional[NDArray[np.float64]] = None,
    independent: Optional[Sequence[int]] = None,
    default: Optional[Grid] = None,
) -> Grid:
    """The SI :class:`Grid` of ``--x .. --rz``: ``default`` (the model's own
    :func:`~pm_dhj.study.grid.default_grid`) where no workspace flag is given; else a missing
    coordinate at ``home`` (6,), but ``rx``/``ry`` over their default ranges where
    ``independent`` (the motion's pose indices; None: every coordinate) drives them."""
    given = {
        c: parse_range(getattr(args, c), "angle" if c.startswith("r") else "length", f"--{c}")
        for c in GRID_COORDS
        if getattr(args, c, None) is not None
    }
    if default is not None and not given:
        return default
    if home is None:
        home = default.poses().reshape(-1, 6)[0] if default is not None else np.zeros(6)
    defaults = getattr(args, "angle_defaults", {})
    coord_defaults = getattr(args, "coord_defaults", {})
    driven = set(range(6) if independent is None else independent)

    def axis(name, index):
        kind = "angle" if name.startswith("r") else "length"
        text = coord_defaults.get(name)
        if name in given:
            return given[name]
        if name in defaults and index in driven and defaults[name] is not None:
            text = defaults[name]
        return parse_range(text, kind, f"--{name}") if text is not None else np.array([home[index]])

    return _grid_of_axes({name: axis(name, k) for k, name in enumerate(GRID_COORDS)})


def _grid_of_axes(axes: dict[str, NDArray[np.float64]]) -> Grid:
    """The four-axis grid of six coordinates' values: the classic ``y, z, rx, ry`` where the
    others stay 0, else the coordinates that vary or are not 0 (at most 4)."""
    names = GRID_COORDS
    used = [c for c in names if len(axes[c]) > 1 or axes[c][0] != 0.0]
    classic: tuple[str, ...] = ("y", "z", "rx", "ry")
    if set(used) <= set(classic):
        coords = classic
    elif len(used) > 4:
        raise InputError(
            f"the workspace sets {len(used)} coordinates ({', '.join(used)}); a grid drives 4: "
            "leave the others at 0"
        )
    else:  # constant coordinates outermost, the varying ones as the maps' axes
        fill = [c for c in names if c not in used][: 4 - len(used)]
        coords = tuple(sorted(fill + used, key=lambda c: (len(axes[c]) > 1, names.index(c))))
    return Grid(**{c: axes[c] for c in coords}, coords=coords)


class EngineDesign(TypedDict):
    """The design keywords of :func:`~pm_dhj.model.registry.make_engine` from the flags."""

    design: Optional[dict[str, str]]
    ra: Optional[str]
    rb: Optional[str]
    l: Optional[str]
    h: Optional[str]


def geometry_of(args: argparse.Namespace) -> EngineDesign:
    """``--set`` as the keyword ``design`` of :func:`~pm_dhj.model.registry.make_engine` and the
    old ``--ra/--rb/--l/--h`` as its keywords of those names (``None`` where not given)."""
    return EngineDesign(
        design=design_texts(args, legacy=False),
        ra=getattr(args, "ra", None),
        rb=getattr(args, "rb", None),
        l=getattr(args, "l", None),
        h=getattr(args, "h", None),
    )
