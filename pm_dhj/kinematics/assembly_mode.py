"""Kinematics stage, assembly mode: which solution of the forward closure a configuration is.

At given actuator values the loops close in several configurations (the Delta's platform
above or below its base, the 2RUS-2RRS's tilted twins). Two signs tell them apart, both
geometric (unit-free, the same in m and mm, independent of any basis the engine picks):

* ``signs`` — per limb, the working-mode sign ``s_i = sign(f_i . v_a,i(B_i))`` of
  :mod:`~pm_dhj.kinematics.working_mode` (the inverse kinematics' branch of the limb; it
  flips at the limb's inverse, type I, singularity);
* ``direct`` — the sign of ``det J_a[independent]``, the platform's independent twist
  components per actuator rate (f x f). ``J_a`` is infinite at a direct (type II) singularity
  and zero at an inverse one, so ``direct`` flips wherever the forward closure's solutions
  meet. None where it is not square (redundant actuation, ``motion: joints``).

A sign within round-off of a singularity is 0 and matches either side. The forward closure
(:func:`~pm_dhj.kinematics.closure.close_by_continuation`) follows the home's assembly mode
until a singularity; :func:`assembly_mode` reports where it landed and whether that is still
the home's mode.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pm_dhj.core.errors import PmDhjError
from pm_dhj.kinematics.cache import once_per_model
from pm_dhj.kinematics.loop_jacobian import screw_free_at
from pm_dhj.kinematics.working_mode import branch_signs, mode_geometry
from pm_dhj.mechanism.record import Mechanism

SINGULAR_COND = 1e9
"""Above this condition number of the unit-free ``J_a[independent]`` its sign is 0."""


@dataclass(frozen=True)
class AssemblyMode:
    """The assembly mode of a configuration and of the home (module docstring).

    Attributes
    ----------
    signs : tuple of int
        Per limb, the working-mode sign in {-1, 0, 1} (empty where the limbs do not decompose).
    direct : int or None
        ``sign(det J_a[independent])`` in {-1, 0, 1}; None where ``J_a`` is not square.
    home_signs, home_direct
        The same at the home configuration.
    """

    signs: tuple
    direct: Optional[int]
    home_signs: tuple
    home_direct: Optional[int]

    @property
    def same_as_home(self) -> bool:
        """Every sign matches the home's (a 0 on either side matches)."""
        clash = any(a * b < 0 for a, b in zip(self.signs, self.home_signs))
        if self.direct is not None and self.home_direct is not None:
            clash |= self.direct * self.home_direct < 0
        return not clash

    def as_record(self) -> dict[str, object]:
        """``{"signs", "direct", "home": {"signs", "direct"}, "same_as_home"}`` (JSON)."""
        return {
            "signs": list(self.signs),
            "direct": self.direct,
            "home": {"signs": list(self.home_signs), "direct": self.home_direct},
            "same_as_home": self.same_as_home,
        }


def _signs(clm, q):
    """Per-limb working-mode signs at the closed configuration ``q`` (nq,)."""
    geometry = mode_geometry(clm)
    if not geometry.actuated_v:
        return ()
    data = clm.model.createData()
    pin.computeJointJacobians(clm.model, data, q)
    signs = branch_signs(
        geometry,
        data.J[None],
        lambda j: (data.oMi[j].rotation[None], data.oMi[j].translation[None]),
    )[0]
    return tuple(int(s) for s in signs)


def _direct(clm, q, ja=None):
    """``sign(det J_a[independent])`` (unit-free) at ``q``; None where not square."""
    motion = clm.motion
    if motion is None or clm.n_actuated != motion.dof:
        return None
    if ja is None:
        try:
            ja = screw_free_at(clm, np.asarray(q, dtype=float)[None]).Ja[0]
        except (np.linalg.LinAlgError, ValueError, PmDhjError):
            return 0
    rows = np.asarray(ja, dtype=float)[list(motion.independent)]
    lengths = np.array([k < 3 for k in motion.independent])
    prismatic = np.array(clm.actuated_lengths, dtype=bool)
    free = rows * np.where(lengths, 1 / clm.size, 1.0)[:, None]
    free = free * np.where(prismatic, clm.size, 1.0)[None, :]
    if not np.all(np.isfinite(free)):
        return 0
    sv = np.linalg.svd(free, compute_uv=False)
    if sv[-1] <= 0 or sv[0] / sv[-1] > SINGULAR_COND:
        return 0
    return int(np.sign(np.linalg.det(free)))


def _home_mode(clm):
    return _signs(clm, clm.q_home), _direct(clm, clm.q_home)


def assembly_mode(
    clm: Mechanism, q: NDArray[np.float64], ja: Optional[NDArray[np.float64]] = None
) -> AssemblyMode:
    """The :class:`AssemblyMode` of the closed configuration ``q`` (nq,) of ``clm`` (``ja``:
    its ``J_a`` (6, f) where the caller has it), with the home's."""
    home_signs, home_direct = once_per_model(clm, "home_assembly_mode", _home_mode)
    return AssemblyMode(_signs(clm, q), _direct(clm, q, ja), home_signs, home_direct)


__all__ = ["AssemblyMode", "SINGULAR_COND", "assembly_mode"]
