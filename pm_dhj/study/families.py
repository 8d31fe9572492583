"""Study stage, design families: what a design optimization varies, and how a design is built.

* a bundled mechanism (``2pus-2prs``, ...): its declared design parameters
  (:attr:`~pm_dhj.model.registry.BundledMechanism.parameters`) are the parameters; a design is
  the closed form, or the URDF its generator writes, loaded;
* a user's own parametric mechanism, a closed-loop ``.xacro``: its ``<xacro:arg>`` are the
  parameters (values in SI); a design is the xacro expanded with them and loaded (generic
  engine only: it has no closed form).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Mapping, Union, cast

import numpy as np
from lxml import etree
from numpy.typing import NDArray

from pm_dhj.core.errors import InputError, ModelError
from pm_dhj.formats.loader import expand_xacro, load
from pm_dhj.model.registry import mechanism as find_mechanism

if TYPE_CHECKING:  # annotations only
    from pm_dhj.build.closed_loop import ClosedLoopModel
    from pm_dhj.core.annotations import PathLike
    from pm_dhj.engines.analytic.base import AnalyticModel
    from pm_dhj.engines.protocol import Engine
    from pm_dhj.model.registry import BundledMechanism


XACRO_NS = "http://www.ros.org/wiki/xacro"


@dataclass(frozen=True)
class BundledFamily:
    """Designs of a bundled mechanism (closed form and generator)."""

    name: str
    has_closed_form = True

    @property
    def mechanism(self) -> BundledMechanism:
        return find_mechanism(self.name)

    def parameters(self) -> tuple[str, ...]:
        """The mechanism's declared design parameters, by name."""
        return self.mechanism.parameter_names

    def reference(self) -> AnalyticModel:
        """The bundled design (default parameters) as its closed form: home, motion, size."""
        return self.mechanism.closed_form()

    def home_pose(self) -> NDArray[np.float64]:
        return self.reference().home_pose

    def independent(self) -> tuple[int, ...]:
        """The indices (into ``x..rz``) of the pose coordinates the mechanism's motion drives."""
        return tuple(self.reference().motion.independent)

    def urdf_text(self, params: Mapping[str, float]) -> str:
        return self.mechanism.generate(**params)

    def engine(
        self, params: Mapping[str, float], unit: str, kind: str, folder: PathLike
    ) -> Engine:
        """The design's closed form (``kind="analytic"``) or its generated URDF, loaded."""
        if kind == "analytic":  # a closed form is an Engine at run time (isinstance holds)
            return cast("Engine", self.mechanism.closed_form(**params).in_unit(unit))
        path = Path(folder) / f"{self.name}.urdf"
        path.write_text(self.urdf_text(params))
        return load(path, length_unit=unit)


@dataclass(frozen=True)
class XacroFamily:
    """Designs of a parametric closed-loop xacro: its ``<xacro:arg>`` set to SI values."""

    path: Path
    has_closed_form = False

    @property
    def name(self) -> str:
        return str(self.path)

    def parameters(self) -> tuple[str, ...]:
        """The names of the file's ``<xacro:arg>`` elements, in order."""
        try:
            root = etree.parse(str(self.path)).getroot()
        except (OSError, etree.XMLSyntaxError) as exc:
            raise ModelError(f"{self.path}: cannot read the xacro ({exc})") from None
        return tuple(e.get("name") for e in root.iter(f"{{{XACRO_NS}}}arg") if e.get("name"))

    @cached_property
    def _reference(self) -> ClosedLoopModel:
        """The file loaded with its default args, once (its home and motion)."""
        return load(self.path)

    def __getstate__(self) -> dict[str, object]:
        """Pickled without the loaded reference (an engine does not pickle; it is reloaded)."""
        return {k: v for k, v in self.__dict__.items() if k != "_reference"}

    def reference(self) -> Engine:
        """The file loaded with its default args: home, motion, size."""
        return self._reference

    def home_pose(self) -> NDArray[np.float64]:
        return self._reference.home_pose

    def independent(self) -> tuple[int, ...]:
        """The indices (into ``x..rz``) of the pose coordinates the file's motion drives."""
        return tuple(self._reference.motion.independent)

    def urdf_text(self, params: Mapping[str, float]) -> str:
        return expand_xacro(self.path, _numbers(params))

    def engine(
        self, params: Mapping[str, float], unit: str, kind: str, folder: PathLike
    ) -> ClosedLoopModel:
        if kind != "generic":
            raise InputError(
                f"{self.path}: a xacro has no closed form; use engine='generic'", param="engine"
            )
        return load(self.path, length_unit=unit, xacro_args=_numbers(params))


def _numbers(params):
    """A design's xacro args: finite numbers only (a design study never passes text)."""
    out = {}
    for name, value in params.items():
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise InputError(f"design parameter {name}: {type(value).__name__} is not a number")
        if not np.isfinite(value):
            raise InputError(f"design parameter {name}: {value} is not finite")
        out[name] = repr(float(value))
    return out


def design_family(model: object) -> Union[BundledFamily, XacroFamily]:
    """The family of ``model``: a ``.xacro`` path, else a bundled mechanism's name."""
    if str(model).endswith(".xacro"):
        path = Path(str(model))
        if not path.exists():
            raise InputError(f"model={str(model)!r}: no such file", param="model")
        return XacroFamily(path)
    return BundledFamily(str(model))


__all__ = ["BundledFamily", "XacroFamily", "design_family"]
