"""DHJ stage, forward Jacobian: constraint-compatible ``J_a`` from the screw-based ``G^T``.

Seed eq. (irk_std): ``[q_dot; 0] = G^T x_dot`` with ``G^T = [G_a^T; G_c^T]`` (actuation rows
first). Seed eq. (frk_std): ``x_dot = J [q_dot; 0]`` with ``J = (G^T)^-1``, so ``J_a`` is the
first ``f`` columns of ``J``. It is found by a linear solve, never an explicit inverse, and does
not depend on which basis of the constraint rows ``G_c^T`` is used.
"""

from __future__ import annotations

from typing import Any, Optional, Union

import numpy as np
from numpy.typing import NDArray

RCOND_SINGULAR = 1e-8
"""Reciprocal condition number below which a unit-free matrix is treated as singular. The loop
closure is accurate to 1e-10 model sizes, so a Jacobian with ``cond`` beyond 1e8 carries no
correct digit of its smallest singular direction on the URDF engine: both engines call it
singular."""


def singular_values(matrices: NDArray[Any]) -> NDArray[Any]:
    """Singular values, descending, of a batch of matrices, shape ``(..., min(r, c))``."""
    return np.linalg.svd(matrices, compute_uv=False)


def is_singular(sv: NDArray[Any], rcond: float = RCOND_SINGULAR) -> Union[bool, NDArray[Any]]:
    """True where ``sv_min / sv_max < rcond`` (or the matrix is zero / not finite)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = sv[..., -1] / sv[..., 0]
    return ~(ratio >= rcond)


def _w_columns_over_length(inverse_jacobian_t, length):
    """``G^T D2``: the ``w`` columns (the last three) divided by ``L`` (..., 6, 6)."""
    gt = np.array(inverse_jacobian_t, dtype=float)
    gt[..., :, 3:] /= np.asarray(length, dtype=float)[..., None, None]
    return gt


def _unit_rows(matrices):
    norms = np.linalg.norm(matrices, axis=-1, keepdims=True)
    return matrices / np.where(norms > 0, norms, 1.0)


def unit_free_inverse_jacobian(
    inverse_jacobian_t: NDArray[Any], length: NDArray[Any]
) -> NDArray[Any]:
    """``G^T`` made dimensionless for deciding singularity: its ``w`` columns divided by the
    characteristic length ``L`` (so every entry of a row has the same unit), then every row
    scaled to unit norm. Its singular values, unlike those of ``G^T``, are the same in every
    length unit.

    Parameters
    ----------
    inverse_jacobian_t : array (..., 6, 6)
    length : array (...)
        ``L`` in the model's length unit (e.g. the platform radius).
    """
    return _unit_rows(_w_columns_over_length(inverse_jacobian_t, length))


def unit_free_singular(
    inverse_jacobian_t: NDArray[Any], length: NDArray[Any], sv: NDArray[Any]
) -> NDArray[Any]:
    """True where :func:`unit_free_inverse_jacobian` is singular (rcond below
    :data:`RCOND_SINGULAR`), given the singular values ``sv`` of ``G^T`` itself.

    The unit-free matrix is ``D1 G^T D2`` with diagonal ``D1`` (row normalisation) and ``D2``
    (``1/L`` on the ``w`` columns), so its rcond is at least ``rcond(G^T) / kappa`` with
    ``kappa = cond(D1) cond(D2)``: only the poses where that bound does not already settle it
    need a second SVD (a few near-singular ones).
    """
    length = np.asarray(length, dtype=float)
    scaled = _w_columns_over_length(inverse_jacobian_t, length)
    rows = np.linalg.norm(scaled, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        kappa = (rows.max(-1) / rows.min(-1)) * np.maximum(length, 1.0 / length)
        rcond = sv[..., -1] / sv[..., 0]
    undecided = ~(rcond / kappa >= RCOND_SINGULAR)
    singular = np.zeros(scaled.shape[:-2], dtype=bool)
    if undecided.any():
        singular[undecided] = is_singular(singular_values(_unit_rows(scaled[undecided])))
    return singular


def forward_jacobian(
    inverse_jacobian_t: NDArray[Any],
    n_actuated: int,
    singular: Optional[NDArray[np.bool_]] = None,
) -> NDArray[Any]:
    """``J_a`` = first ``n_actuated`` columns of ``(G^T)^-1`` (seed eq. frk_std, frk_simp).

    Parameters
    ----------
    inverse_jacobian_t : array, shape (..., 6, 6)
        ``G^T``, actuation rows first, twist ``[v; w]`` at the platform centre.
    n_actuated : int
        Number ``f`` of actuation rows.
    singular : bool array, shape (...), optional
        Poses already known to be singular; their ``J_a`` is NaN instead of raising.

    Returns
    -------
    array, shape (..., 6, f)
        ``x_dot = J_a q_dot``.
    """
    gt = np.asarray(inverse_jacobian_t, dtype=float)
    mask = np.asarray(
        is_singular(singular_values(gt)) if singular is None else singular, dtype=bool
    )
    if gt.shape[-2] != 6:
        return redundant_forward_jacobian(gt, n_actuated, mask)
    safe = np.where(mask[..., None, None], np.eye(6), gt)
    rhs = np.broadcast_to(np.eye(6)[:, :n_actuated], gt.shape[:-2] + (6, n_actuated))
    ja = np.linalg.solve(safe, rhs)
    ja[mask] = np.nan
    return ja


def permitted_twists(inverse_jacobian_t: NDArray[Any], n_actuated: int) -> NDArray[Any]:
    """An orthonormal basis ``T`` (..., 6, f) of the twists with ``G_c^T t = 0`` (the rows
    after the first ``n_actuated``; full rank wherever ``G^T`` is not singular)."""
    g_c = np.asarray(inverse_jacobian_t, dtype=float)[..., n_actuated:, :]
    c = g_c.shape[-2]
    vh = np.linalg.svd(g_c, full_matrices=True)[2]
    return np.swapaxes(vh[..., c:, :], -1, -2)


def redundant_forward_jacobian(
    inverse_jacobian_t: NDArray[Any], n_actuated: int, singular: NDArray[np.bool_]
) -> NDArray[Any]:
    """``J_a = T (G_a^T T)^+`` (..., 6, n_a) where more actuators than freedoms (``n_a > f``,
    ``G^T`` has ``n_a + 6 - f`` rows): ``T`` spans the permitted twists and ``G_a^T T`` (n_a x
    f) is the inverse map on them; ``J_a q_dot_a`` is the twist of consistent actuator rates
    (least squares otherwise). With ``n_a = f`` it is seed eq. frk_std's first columns."""
    gt = np.where(
        singular[..., None, None], np.eye(*inverse_jacobian_t.shape[-2:]), inverse_jacobian_t
    )
    twists = permitted_twists(gt, n_actuated)
    inverse = gt[..., :n_actuated, :] @ twists
    ja = twists @ np.linalg.pinv(inverse)
    ja[singular] = np.nan
    return ja
