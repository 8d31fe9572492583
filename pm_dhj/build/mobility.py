"""Build stage, mobility and control: the declared motion against the loops at home.

The builder refuses a task the loops do not allow, in one ModelError with the numbers: the
mobility against the motion's DoF, the motion's independent components, the actuators'
control of every freedom that moves the platform, and (screw layer) the span of the limbs'
constraint wrenches. A ``motion: joints`` task's selection has one row per actuator.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.errors import ModelError
from pm_dhj.core.grammar import SelectionSpec
from pm_dhj.kinematics import closure
from pm_dhj.kinematics.cache import record_of
from pm_dhj.kinematics.loop_jacobian import (
    LoopFreedoms,
    control_ranks,
    home_freedoms,
    perturbed_configurations,
)
from pm_dhj.kinematics.screws import screw_reference
from pm_dhj.mechanism.record import Mechanism


def mobility(clm: Mechanism, q: NDArray[np.float64]) -> int:
    """``nv - rank(J_c)`` of the unit-free loop-constraint Jacobian at ``q`` (the same in every
    length unit).

    Parameters
    ----------
    clm : Mechanism
        The mechanism (or an engine wrapping one).
    q : ndarray (nq,)
        A configuration.

    Returns
    -------
    int
    """
    mech = record_of(clm)
    return int(mech.model.nv - closure.rank(closure.unit_free_jacobian(mech, q), mech.rank_rcond))


def check_task(mech: Mechanism) -> None:
    """The task's checks: the motion's (:func:`check_task_mobility`), or for a ``motion:
    joints`` platform the actuators' control (:func:`check_joint_control`)."""
    if mech.motion is not None:
        check_task_mobility(mech.source, mech)
    elif mech.platform is not None:
        check_joint_control(mech)


def check_task_mobility(path: str, clm: Mechanism) -> None:
    """The declared motion against the loops at home, by the ranks the evaluation uses: the
    platform's freedoms (rank of the permitted twists ``J_p N``), the motion's independent
    components able to parametrize them, the actuators controlling them, and (screw layer)
    the span of the limbs' constraint wrenches. Each failure is one ModelError with numbers.

    Parameters
    ----------
    path : str
        The file (or model name) for the messages.
    clm : Mechanism
        The mechanism (or an engine wrapping one) with a motion.
    """
    mech = record_of(clm)
    fr, motion = home_freedoms(mech), mech.motion
    assert motion is not None  # a task with a motion (check_task)
    where = f"{path}: at the home configuration"
    if fr.platform != motion.dof:
        raise ModelError(
            f"{path}: mobility at the home configuration is {mech.mobility} (the platform "
            f"{mech.platform!r} has {fr.platform} DoF, {fr.idle} idle) but the declared motion "
            f"{motion.name} has {motion.dof}{_suggest(fr)}"
        )
    assert fr.twists is not None  # a platform is declared
    independent = fr.twists[list(motion.independent)]
    if closure.rank(independent, mech.rank_rcond) < motion.dof:
        raise ModelError(
            f"{where} the platform's permitted twists have no independent "
            f"{motion.name} components (rank {closure.rank(independent)} of {motion.dof}): "
            f"the limbs do not allow this motion{_suggest(fr)}"
        )
    check_joint_control(mech)
    if mech.limbs is not None:
        screw_reference(mech)  # the limbs' constraint wrench span: ModelError if its rank differs


def check_joint_control(clm: Mechanism) -> None:
    """The actuators control every freedom that moves the platform or an actuator (at home or
    close to it); else a ModelError with the counts."""
    mech = record_of(clm)
    fr = home_freedoms(mech)
    if fr.moving != fr.actuated and not _controlled_nearby(mech):
        raise ModelError(
            f"{mech.source}: the actuated joints ({', '.join(mech.actuated)}) do not control the "
            f"motion: with them locked {fr.moving - fr.actuated} DoF still move, at the home "
            f"configuration and near it (rank of the actuator rates {fr.actuated}, platform "
            f"{fr.platform}); lock the joints that must not move (locked:)"
        )


def checked_joint_selection(mech: Mechanism) -> Mechanism:
    """A declared selection of a ``motion: joints`` model has one row per actuated joint: a
    wrong count fails at load, naming the file and the key, not at the first query (a
    warning where actuators were left out: the file's selection counted them)."""
    if not mech.default_selection:
        return mech
    rows = len(SelectionSpec.parse(mech.default_selection, len(mech.point_names)).rows)
    if rows == mech.n_actuated:
        return mech
    message = (
        f"{mech.source}: selection {mech.default_selection!r} has {rows} rows but the "
        f"motion joints has {mech.n_actuated} actuated joints ({', '.join(mech.actuated)})"
    )
    if mech.left_out:  # the file's selection was written for the actuators left out too
        return replace(
            mech, warnings=(*mech.warnings, f"{message}: give a selection of that many rows")
        )
    raise ModelError(f"{message}; give exactly {mech.n_actuated} rows")


def _controlled_nearby(mech: Mechanism) -> bool:
    """True if the actuators control the motion at a closed configuration near home (a home at
    a type II singularity, like the 2PUS-2PRS's, must not fail the check)."""
    for q in perturbed_configurations(mech):
        moving, actuated = control_ranks(mech, q)
        if moving == actuated:
            return True
    return False


def _suggest(fr: LoopFreedoms) -> str:
    """``" (the twists suggest TxTyRz)"``: the motion type of the best-pivoted components."""
    if not fr.platform or fr.twists is None:
        return ""
    import scipy.linalg  # heavy (0.25 s): only for this error's suggestion

    pivots = scipy.linalg.qr(fr.twists.T, pivoting=True)[2][: fr.platform]
    name = "".join(("T" if k < 3 else "R") + "xyz"[k % 3] for k in sorted(pivots))
    return f" (the permitted twists suggest {name})"


__all__ = [
    "check_joint_control",
    "check_task",
    "check_task_mobility",
    "checked_joint_selection",
    "mobility",
]
