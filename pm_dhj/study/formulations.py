"""Study stage, formulations: dimensionally homogeneous (or not) Jacobians, side by side.

Every formulation maps the same ``G^T`` / ``J_a`` of a pose to a matrix whose condition number
is the index; :data:`FORMULATIONS` documents each one's formula, units and invariances. With
``f`` DoF, ``I`` the independent twist components (motion type) and ``D`` the dependent ones:

================  ======================================================  =======================
name              matrix                                                  units (linear / rotary)
================  ======================================================  =======================
conventional      ``G^T`` (6x6)                                           mixed: 1 and length
char_length_geom  ``diag(I3, L I3) J_a`` rows I, ``L`` = platform radius  1 / length
char_length_opt   same, ``L`` minimising its condition number             1 / length
translation       ``J_a`` rows I that are translations                    1 / length
rotation          ``J_a`` rows I that are rotations                       1/length / 1
point_full        ``V_p J_a`` (3m x f, dependent motion kept)             1 / length
extended          ``S V_p J_a`` (f x f, seed eq. jdh)                     1 / length
projection        ``P V_p J_a``, ``P`` projects out range(V_p,D)          1 / length
================  ======================================================  =======================
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pm_dhj.core.spatial import point_velocity_matrix
from pm_dhj.dhj.forward_jacobian import is_singular, singular_values
from pm_dhj.dhj.indices import condition_number

if TYPE_CHECKING:  # annotations only
    from pm_dhj.core.conventions import MotionType
    from pm_dhj.dhj.evaluate import Evaluation


FORMULATIONS = {
    "conventional": {
        "formula": "G^T (actuation and constraint wrenches)",
        "units": "mixed: force rows dimensionless, moment rows length",
        "invariant_to": "nothing: cond changes with the length unit",
        "unit_invariant": False,
    },
    "char_length_geom": {
        "formula": "diag(I, L I) J_a restricted to the independent rows, L = platform radius",
        "units": "homogeneous (1 for linear actuators, length for rotary)",
        "invariant_to": "the length unit (L scales with it); not to the choice of L",
        "unit_invariant": True,
    },
    "char_length_opt": {
        "formula": "diag(I, L* I) J_a on the independent rows, L* = argmin_L cond (per pose)",
        "units": "homogeneous",
        "invariant_to": "the length unit and the choice of L; L* is pose-dependent, so no "
        "global index",
        "unit_invariant": True,
    },
    "translation": {
        "formula": "translational independent rows of J_a (Robotics Toolbox style 'trans' part)",
        "units": "homogeneous within the block",
        "invariant_to": "the length unit; says nothing about the rotations",
        "unit_invariant": True,
    },
    "rotation": {
        "formula": "rotational independent rows of J_a ('rot' part)",
        "units": "homogeneous within the block",
        "invariant_to": "the length unit; says nothing about the translations",
        "unit_invariant": True,
    },
    "point_full": {
        "formula": "V_p J_a, all components of all platform points (Kim & Ryu style)",
        "units": "homogeneous",
        "invariant_to": "the length unit and the choice of components; includes dependent motion",
        "unit_invariant": True,
    },
    "extended": {
        "formula": "S V_p J_a with the extended selection S (seed eq. jdh)",
        "units": "homogeneous",
        "invariant_to": "the length unit; not to the choice of S (erratum 4)",
        "unit_invariant": True,
    },
    "projection": {
        "formula": "P V_p J_a, P = I - V_D V_D^+ (V_D = dependent columns of V_p)",
        "units": "homogeneous",
        "invariant_to": "the length unit, the basis of the dependent motion and any selection "
        "choice; "
        "depends on the chosen points",
        "unit_invariant": True,
    },
    "transmission": {
        "formula": "1 / LTI, LTI = min_i min(ITI_i, OTI_i) (Wang, Wu & Liu 2010): force/motion "
        "transmission, not velocity conditioning",
        "units": "dimensionless (ratios of reciprocal products)",
        "invariant_to": "the length unit, the frame and the chosen points",
        "unit_invariant": True,
    },
}


def _cond(matrices, dof=6):
    """cond per matrix; ``inf`` where singular or undefined (J_a does not exist where G^T is
    singular, so those matrices hold NaN). Every matrix here is a product with ``J_a`` (6 x n)
    of rank ``dof`` at most: the structural zero singular values of a redundant arm (n = 7) or
    of a redundantly actuated PM (n_a > f) are left out."""
    finite = np.all(np.isfinite(matrices), axis=(-2, -1))
    sv = singular_values(np.where(finite[..., None, None], matrices, 0.0))[..., :dof]
    return np.where(is_singular(sv) | ~finite, np.inf, condition_number(sv))


def char_length_matrix(
    ja: NDArray[np.float64], motion: MotionType, length: ArrayLike
) -> NDArray[np.float64]:
    """``diag(I, L I) J_a`` on the independent rows; ``length`` broadcast over poses."""
    scale = np.ones(ja.shape[:-2] + (6,))
    scale[..., 3:] = np.asarray(length)[..., None]
    return (scale[..., :, None] * ja)[..., list(motion.independent), :]


def optimal_char_length(
    ja: NDArray[np.float64], motion: MotionType, guess: float
) -> NDArray[np.float64]:
    """Per pose, ``L*`` minimising cond(diag(I, L I) J_a) (1-D search over log L)."""
    from scipy.optimize import minimize_scalar  # heavy (0.4 s): only for this study

    out = np.full(ja.shape[0], np.nan)
    for i, pose_ja in enumerate(ja):
        if not np.all(np.isfinite(pose_ja)):
            continue

        def log_cond(log_length, pose_ja=pose_ja):
            matrix = char_length_matrix(pose_ja, motion, np.exp(log_length))
            return float(np.log(_cond(matrix, motion.dof)))

        res = minimize_scalar(
            log_cond,
            bounds=(np.log(guess) - 8, np.log(guess) + 8),
            method="bounded",
            options={"xatol": 1e-10},
        )
        out[i] = np.exp(res.x)
    return out


def projection_matrix(points: NDArray[np.float64], motion: MotionType) -> NDArray[np.float64]:
    """``P = I - V_D V_D^+`` (N, 3m, 3m): removes what the dependent motion contributes."""
    vd = point_velocity_matrix(points)[..., list(motion.dependent)]
    if vd.shape[-1] == 0:
        return np.broadcast_to(np.eye(vd.shape[-2]), vd.shape[:-1] + (vd.shape[-2],)).copy()
    return np.eye(vd.shape[-2]) - vd @ np.linalg.pinv(vd)


def _inverse_lti(ev):
    """``1 / LTI`` per pose (inf where LTI is 0, NaN where it is not defined)."""
    with np.errstate(divide="ignore"):
        return 1.0 / np.asarray(ev.lti, dtype=float)


def compare(ev: Evaluation, motion: MotionType, length: float) -> dict[str, NDArray[np.float64]]:
    """Condition numbers of every formulation for an :class:`~pm_dhj.dhj.evaluate.Evaluation`.

    ``length`` is the platform radius in the evaluation's unit. Returns name -> array (N,).
    """
    ja, points = ev.Ja, ev.state.points
    trans = [i for i in motion.independent if i < 3]
    rot = [i for i in motion.independent if i >= 3]
    vp_ja = point_velocity_matrix(points) @ ja
    f = motion.dof
    out = {
        "conventional": ev.cond_G,
        "char_length_geom": _cond(char_length_matrix(ja, motion, np.full(len(ja), length)), f),
        "char_length_opt": _cond(
            char_length_matrix(ja, motion, optimal_char_length(ja, motion, length)), f
        ),
        "translation": _cond(ja[:, trans], len(trans)) if trans else np.full(len(ja), np.nan),
        "rotation": _cond(ja[:, rot], len(rot)) if rot else np.full(len(ja), np.nan),
        "point_full": _cond(vp_ja, f),
        "extended": ev.cond_Jdh,
        "projection": _cond(projection_matrix(points, motion) @ vp_ja, f),
        "transmission": _inverse_lti(ev),
    }
    return {k: np.where(ev.reachable, v, np.nan) for k, v in out.items()}
