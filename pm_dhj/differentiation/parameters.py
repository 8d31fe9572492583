"""Sensitivity stage, parameters: a bundled mechanism's own design parameters.

The generated 2PUS-2PRS (:func:`pm_dhj.model.generator.pm_2pus_2prs_urdf`) places its parts
from three lengths: ``rb`` the sliders' base radius (the origins ``slider_i.xyz = rb e_i``),
``ra`` the platform radius (the platform side of each loop ``sph_i`` and the selected point
``B_i``, both at ``ra e_i`` on the platform) and ``l`` the rods' length (the rod side of each
loop, ``l`` along the rod from its joint). Their derivatives are the chain rule through those
placements: a sum of joint-origin screws (``rb``) and of anchor displacements (``ra``, ``l``)
along the radial or rod directions, one :class:`~pm_dhj.differentiation.loops.Direction`
each. (The generator also turns each rod frame so that the rod points from its joint to the
platform at home; at a given pose only the rod's length matters, so that turn has no first
order effect: the finite differences of the regenerated model check it.)
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Optional

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.errors import InputError

if TYPE_CHECKING:  # annotations only
    from pm_dhj.differentiation.loops import LoopDifferential

MECHANISM_PARAMETERS = {"2pus-2prs": ("ra", "rb", "l")}
"""The bundled mechanisms whose own parameters are differentiated, and those parameters."""
LENGTH_PARAMETERS = frozenset(p for names in MECHANISM_PARAMETERS.values() for p in names)
"""Every mechanism parameter here is a length (its derivatives are per length unit)."""
CONSISTENT = 1e-9
"""Relative spread of the radii (lengths) that ``ra``, ``rb`` (``l``) set, beyond which the
model is not one that the parameter describes."""


def _unit(vector: NDArray[np.float64]) -> tuple[NDArray[np.float64], float]:
    n = float(np.linalg.norm(vector))
    return vector / n, n


def _fail(diff: LoopDifferential, name: str, why: str) -> InputError:
    return InputError(
        f"wrt={name!r}: {', '.join(MECHANISM_PARAMETERS['2pus-2prs'])} are the generated "
        f"2PUS-2PRS's own parameters (pm_dhj.load('2pus-2prs')); {diff.clm.source}: {why}",
        param="wrt",
    )


def _check_same(diff: LoopDifferential, name: str, sizes: list, what: str) -> None:
    values = np.asarray(sizes, float)
    if np.ptp(values) > CONSISTENT * max(float(np.max(values)), 1e-300):
        raise _fail(diff, name, f"the {what} differ ({np.round(values, 9).tolist()}): no "
                    f"single {name} places them")


def _limbs(diff: LoopDifferential, name: str) -> list:
    """Per limb ``i`` = 1..4: ``(slider joint id, loop index, platform side, rod side)``."""
    model, clm = diff.model, diff.clm
    loops = {cm.name: c for c, cm in enumerate(clm.constraint_models)}
    out = []
    for i in range(1, 5):
        joint, loop = f"slider_{i}", f"sph_{i}"
        if not model.existJointName(joint) or loop not in loops:
            raise _fail(diff, name, f"no joint {joint!r} and spherical loop {loop!r}")
        c = loops[loop]
        cm = clm.constraint_models[c]
        if cm.residualSize() != 3 or diff.platform_joint not in (cm.joint1_id, cm.joint2_id):
            raise _fail(diff, name, f"loop {loop!r} is not a spherical joint on the platform")
        platform = 1 if cm.joint1_id == diff.platform_joint else 2
        out.append((model.getJointId(joint), c, platform, 3 - platform))
    return out


def mechanism_direction(diff: LoopDifferential, name: str) -> Optional[tuple]:
    """``(xi (s, 6), moved (s, njoints), shifts)`` of the mechanism parameter ``name`` (module
    docstring), or None where ``name`` is none."""
    if name not in LENGTH_PARAMETERS:
        return None
    model, data, clm = diff.model, diff.data, diff.clm
    limbs = _limbs(diff, name)
    xi, moved = np.zeros((0, 6)), np.zeros((0, model.njoints))
    shifts: dict[tuple, NDArray[np.float64]] = {}
    if name == "rb":
        rows, sizes = [], []
        for joint, *_ in limbs:
            parent = data.oMi[model.parents[joint]]
            radial, size = _unit(np.asarray(model.jointPlacements[joint].translation, float))
            sizes.append(size)
            rows.append(np.concatenate([parent.rotation @ radial, np.zeros(3)]))
            mask = np.zeros(model.njoints)
            mask[list(diff.subtrees[joint])] = 1.0
            moved = np.vstack([moved, mask])
        _check_same(diff, name, sizes, "sliders' distances from the base origin")
        return np.array(rows), moved, shifts
    centre = data.oMi[diff.platform_joint].translation
    sizes = []
    for _joint, c, platform, rod in limbs:
        cm = clm.constraint_models[c]
        anchors = diff._anchors(cm)
        if name == "ra":
            radial, size = _unit(anchors[platform - 1] - centre)
            shifts[("loop", c, platform)] = radial
            for k, point in enumerate(diff.points):  # the selected point at that anchor
                if np.linalg.norm(point - anchors[platform - 1]) <= CONSISTENT * clm.size:
                    shifts[("point", k)] = radial
        else:
            rod_joint = cm.joint1_id if rod == 1 else cm.joint2_id
            along, size = _unit(anchors[rod - 1] - data.oMi[rod_joint].translation)
            shifts[("loop", c, rod)] = along
        sizes.append(size)
    what = "platform joints' distances from its centre" if name == "ra" else "rods' lengths"
    _check_same(diff, name, sizes, what)
    return xi, moved, shifts


__all__ = ["LENGTH_PARAMETERS", "MECHANISM_PARAMETERS", "mechanism_direction"]
