"""Model stage, registry: the one table of bundled mechanisms, and engines built from user options.

Each bundled mechanism has a name (``2pus-2prs``, ...), a closed-form engine, a URDF generator,
a generated file in ``models/urdf/`` and its declared design parameters
(:class:`DesignParameter`: name, unit, meaning, default), the names ``--set``, ``design=`` and
``optimize --param`` take. :func:`make_engine` turns the CLI's and the API's model options (a
name or a path, an engine kind, a length unit, a design) into an
:class:`~pm_dhj.engines.protocol.Engine`.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
from dataclasses import dataclass
from multiprocessing.util import Finalize
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Mapping, Optional, Union, cast

import numpy as np

from pm_dhj.core.errors import InputError, ModelError
from pm_dhj.core.units import parse_quantity
from pm_dhj.engines.analytic import (
    AnalyticModel,
    Delta,
    GoughStewart6UPS,
    Pm2PUS2PRS,
    Pm2RUS2RRS,
    Pm3PRS,
    Pm3RPS,
    Pm3RRR,
    Pm3UPU,
    Pm4RRR,
)
from pm_dhj.engines.generic import ClosedLoopModel
from pm_dhj.engines.protocol import Engine
from pm_dhj.engines.serial import SerialArm
from pm_dhj.formats import loader, mjcf_write, robots
from pm_dhj.formats.bundled import MJCF_DIR, MODELS_DIR
from pm_dhj.model import generator

if TYPE_CHECKING:  # annotations only
    from pm_dhj.core.annotations import PathLike

BUNDLED_MJCF = MJCF_DIR / "pm_2pus_2prs.xml"
"""The 2PUS-2PRS as MJCF (``pm-dhj model 2pus-2prs --format mjcf``)."""
FORMATS = ("urdf", "mjcf")
DEFAULT_MECHANISM = "2pus-2prs"
ENGINE_KINDS = ("generic", "analytic")


@dataclass(frozen=True)
class DesignParameter:
    """One design parameter of a bundled mechanism: what ``pm-dhj model NAME --set NAME=VALUE``,
    ``sweep(design={NAME: VALUE})`` and ``optimize --param NAME=LOW:HIGH`` set.

    Attributes
    ----------
    name : str
        The closed form's field and the generator's keyword (``ra``, ``l2``, ``beta_b``).
    unit : str
        ``"length"`` (SI value in m), ``"angle"`` (rad) or ``""`` (a pure number).
    meaning : str
        One line: what the value is on the machine.
    default : float
        The SI value of the bundled model.
    """

    name: str
    unit: str
    meaning: str
    default: float

    def shown(self, value: Optional[float] = None) -> str:
        """``value`` (default: :attr:`default`) with its unit: ``0.2 m``, ``10 deg``."""
        v = self.default if value is None else value
        if self.unit == "angle":
            return f"{math.degrees(v):.6g} deg"
        return f"{v:.6g} m" if self.unit == "length" else f"{v:.6g}"


def _declare(closed_form: type[AnalyticModel], **meanings: str) -> tuple[DesignParameter, ...]:
    """The parameters named in ``meanings`` (in that order), units and defaults from the
    closed form's fields (an angle field is one of its ``_not_lengths``)."""
    return tuple(
        DesignParameter(
            name,
            "angle" if name in closed_form._not_lengths else "length",
            meaning,
            float(getattr(closed_form, name)),
        )
        for name, meaning in meanings.items()
    )


_RA = "platform radius: platform centre to each platform joint"
_RB = "base radius: base centre to each base joint (or rail)"
_HOME = "height of the home pose (platform centre above the base)"


@dataclass(frozen=True)
class BundledMechanism:
    """A bundled mechanism: closed form, URDF generator (SI keywords: the names of
    :attr:`parameters`), its generated file and its declared design parameters."""

    name: str
    closed_form: type[AnalyticModel]
    generate: Callable[..., str]
    urdf_name: str
    parameters: tuple[DesignParameter, ...] = ()

    @property
    def urdf(self) -> Path:
        """Path of the bundled (generated) URDF."""
        return MODELS_DIR / self.urdf_name

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """The names of :attr:`parameters`, in order."""
        return tuple(p.name for p in self.parameters)

    def parameter(self, name: str) -> DesignParameter:
        """The parameter ``name``, or an InputError naming it and listing the known ones."""
        for p in self.parameters:
            if p.name == name:
                return p
        raise InputError(
            f"design={name}: no design parameter of {self.name} "
            f"(its parameters: {', '.join(self.parameter_names)})",
            param="design",
        )

    def design_values(
        self, design: Optional[Mapping[str, object]] = None, **legacy: object
    ) -> dict[str, float]:
        """``design`` (name -> SI number, or text with a unit such as ``"480mm"``,
        ``"30deg"``) checked against :attr:`parameters`, in SI; ``legacy`` are the old
        keywords (``ra=``, ``l=``; ``None``: not given), which say the same.

        Raises
        ------
        InputError
            An unknown name (the message lists the known ones), a value that is not a
            finite number, a length that is not positive, a parameter given twice.
        """
        if design is not None and not isinstance(design, Mapping):
            raise InputError(
                f"design={design!r}: give a mapping parameter -> value, e.g. "
                f"{{{self.parameter_names[0]!r}: 0.2}}",
                param="design",
            )
        values = {}
        for name, given in (design or {}).items():
            p = self.parameter(str(name))
            values[p.name] = si_value(p, given, f"design={p.name}", "design")
        for key, given in legacy.items():
            if given is None:
                continue
            if key not in self.parameter_names:
                raise InputError(
                    f"{key}= does not apply to {self.name} (its parameters: "
                    f"{', '.join(self.parameter_names)})",
                    param=key,
                )
            if key in values:
                raise InputError(f"{key}= and design={key}: give it once", param=(key, "design"))
            values[key] = si_value(self.parameter(key), given, f"{key}=", key)
        return values


def si_value(p: DesignParameter, given: object, what: str, param: Optional[str] = None) -> float:
    """One design value in SI: a number as it is, a text (``"480mm"``, ``"30deg"``, bare: SI)
    through :func:`~pm_dhj.core.units.parse_quantity`; ``what`` names it in errors, which name
    the API parameter ``param``."""
    if isinstance(given, str):
        kind = "angle" if p.unit == "angle" else "length"
        try:
            value = parse_quantity(given, kind, what=what)
        except InputError as exc:
            raise InputError(str(exc), param=param) from None
    elif isinstance(given, bool) or not isinstance(given, (int, float, np.integer, np.floating)):
        raise InputError(
            f"{what}: {given!r} is not a number (SI) nor a text with a unit", param=param
        )
    else:
        value = float(given)
    if not math.isfinite(value):
        raise InputError(f"{what}: {value!r} is not finite", param=param)
    if p.unit == "length" and not value > 0:
        raise InputError(f"{what}: must be a positive length, got {value:g} m", param=param)
    return value


Mechanism = BundledMechanism
"""The old name of :class:`BundledMechanism` (``pm_dhj.mechanism.Mechanism`` is the record)."""

_RINGS = {"ra": _RA, "rb": _RB}
MECHANISMS = {
    m.name: m
    for m in (
        BundledMechanism(
            "2pus-2prs",
            Pm2PUS2PRS,
            generator.pm_2pus_2prs_urdf,
            "pm_2pus_2prs.urdf",
            _declare(
                Pm2PUS2PRS,
                **_RINGS,
                l="rod length: universal or revolute joint on the slider to the spherical joint",
                home_z=_HOME,
            ),
        ),
        BundledMechanism(
            "2rus-2rrs",
            Pm2RUS2RRS,
            generator.pm_2rus_2rrs_urdf,
            "pm_2rus_2rrs.urdf",
            _declare(
                Pm2RUS2RRS,
                **_RINGS,
                h="crank length: actuated revolute at the base to the crank's end",
                l="rod length: crank's end to the spherical joint",
                home_z=_HOME,
            ),
        ),
        BundledMechanism(
            "3-prs",
            Pm3PRS,
            generator.pm_3prs_urdf,
            "pm_3prs.urdf",
            _declare(
                Pm3PRS,
                **_RINGS,
                l="rod length: revolute on the slider to the spherical joint",
                home_z=_HOME,
            ),
        ),
        BundledMechanism(
            "3-rps",
            Pm3RPS,
            generator.pm_3rps_urdf,
            "pm_3rps.urdf",
            _declare(Pm3RPS, **_RINGS, home_z=_HOME),
        ),
        BundledMechanism(
            "6-ups",
            GoughStewart6UPS,
            generator.gough_stewart_urdf,
            "pm_6ups.urdf",
            _declare(
                GoughStewart6UPS,
                **_RINGS,
                home_z=_HOME,
                beta_b="half-angle between the two base joints of a pair (about the base centre)",
                beta_p="half-angle between the two platform joints of a pair",
            ),
        ),
        BundledMechanism(
            "3-rrr",
            Pm3RRR,
            generator.pm_3rrr_urdf,
            "pm_3rrr.urdf",
            _declare(
                Pm3RRR,
                **_RINGS,
                l1="proximal link: actuated revolute to the elbow",
                l2="distal link: elbow to the platform revolute",
            ),
        ),
        BundledMechanism(
            "4-rrr",
            Pm4RRR,
            generator.pm_4rrr_urdf,
            "pm_4rrr.urdf",
            _declare(
                Pm4RRR,
                **_RINGS,
                l1="proximal link: actuated revolute to the elbow",
                l2="distal link: elbow to the platform revolute",
            ),
        ),
        BundledMechanism(
            "delta",
            Delta,
            generator.delta_urdf,
            "pm_delta.urdf",
            _declare(
                Delta,
                **_RINGS,
                l1="arm length: actuated revolute to the elbow",
                l2="forearm length: the parallelogram's rods",
                w="parallelogram width: the bars between the two rods",
                home_z=_HOME,
            ),
        ),
        BundledMechanism(
            "3-upu",
            Pm3UPU,
            generator.pm_3upu_urdf,
            "pm_3upu.urdf",
            _declare(Pm3UPU, **_RINGS, home_z=_HOME),
        ),
    )
}
"""name -> :class:`BundledMechanism` (the names ``pm-dhj model`` and ``--model`` take)."""

BUNDLED_MODEL = MECHANISMS[DEFAULT_MECHANISM].urdf
"""The default model (generated by ``pm-dhj model 2pus-2prs``)."""


def generate(
    name: str,
    format: str = "urdf",
    design: Optional[Mapping[str, object]] = None,
    **geometry: object,
) -> str:
    """The text of bundled mechanism ``name`` with its design parameters set: its closed-loop
    URDF, or (``format="mjcf"``) the same machine as MJCF
    (:func:`pm_dhj.formats.mjcf_write.mjcf_text`).

    Parameters
    ----------
    name : str
        A bundled mechanism (:data:`MECHANISMS`).
    format : {"urdf", "mjcf"}
    design : mapping, optional
        Design parameter -> SI number or text with a unit (``{"l2": 0.48}``,
        ``{"beta_b": "15deg"}``): names of :attr:`BundledMechanism.parameters`.
    **geometry
        The same as keywords (``ra=0.25``), as before ``design=`` existed.
    """
    entry = mechanism(name)
    text = entry.generate(**entry.design_values(design, **geometry))
    if format == "urdf":
        return text
    if format != "mjcf":
        raise InputError(f"format={format!r}: use {' or '.join(FORMATS)}", param="format")
    with tempfile.TemporaryDirectory(prefix="pm_dhj-model-") as folder:
        urdf = Path(folder) / entry.urdf_name
        urdf.write_text(text)
        try:
            return mjcf_write.mjcf_text(loader.load_urdf(urdf))
        except ModelError as exc:
            raise ModelError(str(exc).replace(str(urdf), f"mechanism {name!r}")) from None


def with_legacy(
    design: Optional[Mapping[str, object]], legacy: Mapping[str, object]
) -> Optional[dict[str, object]]:
    """``design=`` and the old keywords (``ra=``, ``l=``; ``None``: not given) as one mapping
    (``None`` where neither gives anything); a parameter given both ways is an InputError."""
    if design is not None and not isinstance(design, Mapping):
        raise InputError(
            f"design={design!r}: give a mapping parameter -> value, e.g. {{'l': 0.6}}",
            param="design",
        )
    out = dict(design or {})
    for key, value in legacy.items():
        if value is None:
            continue
        if key in out:
            raise InputError(f"{key}= and design={key}: give it once", param=(key, "design"))
        out[key] = value
    return out if out or design is not None else None


def mechanism(name: object) -> BundledMechanism:
    """The bundled :class:`BundledMechanism` called ``name``, or an InputError listing the
    known ones."""
    try:
        return MECHANISMS[str(name)]
    except KeyError:
        raise InputError(
            f"no bundled mechanism named {name!r}; use one of {', '.join(MECHANISMS)}"
        ) from None


def design_values(name: str, design: Optional[Mapping[str, object]] = None) -> dict[str, float]:
    """:meth:`BundledMechanism.design_values` of mechanism ``name``: ``design`` in SI."""
    return mechanism(name).design_values(design)


def geometry_values(name: str, **given: Optional[str]) -> dict[str, float]:
    """Design values of mechanism ``name`` from the old flags' option strings (``--ra 250mm``;
    SI or with units), in SI; options that are ``None`` keep the defaults."""
    entry = mechanism(name)
    values = {}
    for key, text in given.items():
        if text is None:
            continue
        if key not in entry.parameter_names:
            raise InputError(
                f"--{key} does not apply to {name} (its parameters: "
                f"{', '.join(entry.parameter_names)})"
            )
        values[key] = si_value(entry.parameter(key), text, f"--{key}")
    return values


_DESIGNED: dict[tuple[str, tuple[tuple[str, float], ...]], Path] = {}


def designed_urdf(name: str, values: Mapping[str, float]) -> Path:
    """The URDF of mechanism ``name`` with the SI design ``values``, written once per process
    into a private temporary folder (``mkdtemp``: random name, this user only; removed at exit):
    what the generic engine loads, and reloads in another unit."""
    key = (str(name), tuple(sorted((k, float(v)) for k, v in values.items())))
    if key not in _DESIGNED:
        if not _FOLDER:
            folder = tempfile.mkdtemp(prefix="pm_dhj-design-")
            # removed at exit, in a worker process too (multiprocessing runs these finalizers
            # where atexit does not; a forked worker does not inherit its parent's)
            Finalize(None, shutil.rmtree, args=(folder, True), exitpriority=0)
            _FOLDER.append(Path(folder))
        text = mechanism(name).generate(**values)
        stem = mechanism(name).urdf_name[: -len(".urdf")]
        fd, made = tempfile.mkstemp(prefix=f"{stem}-", suffix=".urdf", dir=_FOLDER[0])
        with os.fdopen(fd, "w") as fh:  # a new file of a random name: no link followed
            fh.write(text)
        _DESIGNED[key] = Path(made)
    return _DESIGNED[key]


_FOLDER: list[Path] = []


MODEL_SUFFIXES = (".urdf", ".xacro", ".xml")


def resolve_model(model: object) -> Path:
    """A model path, or the name of a bundled mechanism (``3-prs``) -> its file's path.

    A name that is neither a file nor a bundled mechanism (and does not look like a path) is an
    InputError listing the bundled names."""
    if model is None:
        return BUNDLED_MODEL
    if str(model) in MECHANISMS:
        return MECHANISMS[str(model)].urdf
    path = Path(str(model))
    looks_like_a_file = path.suffix in MODEL_SUFFIXES or len(path.parts) > 1
    if not path.exists() and not looks_like_a_file:
        raise InputError(
            f"model={str(model)!r}: no such file and no bundled mechanism of that name; "
            f"bundled: {', '.join(MECHANISMS)}; robots of example-robot-data: erd:NAME",
            param="model",
        )
    return path


def load(
    model: object = None,
    length_unit: str = "m",
    xacro_args: Optional[Mapping[str, object]] = None,
    task: Optional[PathLike] = None,
    **arm: object,
) -> Union[ClosedLoopModel, SerialArm]:
    """Load a closed-loop URDF, xacro, MJCF or SDF given by path, or a bundled mechanism by
    name (``"3-prs"``; default the 2PUS-2PRS), as the URDF engine in ``length_unit``; or a
    robot of example-robot-data: a closed-loop one (``"erd:cassie"``) as the URDF engine, a
    serial arm (``"erd:ur5"``, keywords ``frame`` and ``points``) as a
    :class:`~pm_dhj.engines.serial.SerialArm`.

    ``xacro_args`` (name -> value) set a xacro's ``<xacro:arg>`` s; ``task`` is a task file
    (its keys complete the model: README "Task keys"), for files in read-only places. See
    :func:`pm_dhj.formats.loader.load` and :func:`pm_dhj.formats.robots.load_robot`.
    """
    if robots.is_robot_name(model):
        if xacro_args:
            raise InputError(f"{model}: xacro args apply to a .xacro model")
        closed = robots.closed_loop_path(model)
        if closed is not None:
            if arm:
                raise InputError(f"{sorted(arm)} apply to a serial arm, not to {model}")
            return loader.load(closed, length_unit=length_unit, task=task)
        if task is not None:
            raise InputError(
                f"task={str(task)!r}: {model} is a serial arm; a task file is for closed-loop "
                "models",
                param="task",
            )
        # frame= and points=, load_robot's keywords (it refuses others)
        return robots.load_robot(model, length_unit=length_unit, **cast(dict[str, Any], arm))
    if arm:
        raise InputError(f"{sorted(arm)} apply to a serial arm (erd:NAME), not to {model}")
    return loader.load(
        resolve_model(model), length_unit=length_unit, xacro_args=xacro_args, task=task
    )


def make_engine(
    kind: str = "generic",
    unit: str = "m",
    model: object = None,
    xacro_args: Optional[Mapping[str, object]] = None,
    task: Optional[PathLike] = None,
    *,
    design: Optional[Mapping[str, object]] = None,
    **geometry: object,
) -> Union[Engine, AnalyticModel]:
    """The engine ``kind`` (``"generic"``: the URDF; ``"analytic"``: the closed form) of
    ``model`` (a path or a bundled name; default 2pus-2prs) in length unit ``unit``.

    Parameters
    ----------
    design : mapping, optional
        Design parameters of a bundled mechanism (name -> SI number or text with a unit, e.g.
        ``{"l2": 0.48}``; :attr:`BundledMechanism.parameters`): the closed form built with
        them, or (generic) the URDF generated with them (:func:`designed_urdf`), loaded.
    **geometry
        The old keywords ``ra``, ``rb``, ``l``, ``h`` (``None``: not given): the same as
        ``design=``.
    """
    if kind == "analytic":
        if task is not None:
            raise InputError(
                "task: a task file applies to a model file (kind='generic')", param=("task", "kind")
            )
        if xacro_args:
            raise InputError(
                "xacro_args= apply to a xacro model (kind='generic')", param=("xacro_args", "kind")
            )
        entry = mechanism(model or DEFAULT_MECHANISM)
        return entry.closed_form(**entry.design_values(design, **geometry)).in_unit(unit)
    if kind == "generic":
        if design or any(v is not None for v in geometry.values()):
            return _designed_engine(model, design, geometry, unit, (xacro_args, task))
        return load(model, length_unit=unit, xacro_args=dict(xacro_args or {}), task=task)
    raise InputError(f"unknown engine {kind!r}; use {' or '.join(ENGINE_KINDS)}")


def _designed_engine(model, design, geometry, unit, file_options):
    """The generic engine of a bundled mechanism generated with its design set."""
    name = DEFAULT_MECHANISM if model is None else str(model)
    if name not in MECHANISMS:
        raise InputError(
            f"design= sets the parameters of a bundled mechanism ({', '.join(MECHANISMS)}); "
            f"model={name!r} is none (a .xacro takes xacro_args=)",
            param=("design", "model"),
        )
    xacro_args, task = file_options
    if xacro_args or task is not None:
        raise InputError(
            f"{name}: xacro_args= and task= apply to a model file, not to a bundled "
            "mechanism's design",
            param=("xacro_args", "task"),
        )
    values = mechanism(name).design_values(design, **geometry)
    return loader.load(designed_urdf(name, values), length_unit=unit)
