"""DHJ stage, indices: ``J_dh = S V_p J_a`` (seed eq. jdh), condition numbers, LCI, GCI.

All functions are batched over leading dimensions. Indices of a singular matrix are reported
as ``inf`` (condition numbers) or ``0`` (LCI, manipulability) rather than raising.
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np
from numpy.typing import ArrayLike, NDArray


def dimensionally_homogeneous_jacobian(
    selection: NDArray[Any], point_velocity: NDArray[Any], forward_jac: NDArray[Any]
) -> NDArray[Any]:
    """``J_dh = S V_p J_a`` (seed eq. jdh), shape ``(..., f, f)``.

    Parameters
    ----------
    selection : array (..., f, 3m)
        Extended selection matrix ``S``.
    point_velocity : array (..., 3m, 6)
        ``V_p`` (seed eq. vp).
    forward_jac : array (..., 6, f)
        ``J_a`` (seed eq. frk_simp).
    """
    return selection @ point_velocity @ forward_jac


def condition_number(sv: NDArray[Any]) -> NDArray[Any]:
    """2-norm condition number ``sigma_max / sigma_min`` from singular values (descending).

    >>> float(condition_number(np.array([4.0, 2.0])))
    2.0
    >>> float(condition_number(np.array([1.0, 0.0])))
    inf
    """
    sv = np.asarray(sv, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = sv[..., 0] / sv[..., -1]
    return np.where(sv[..., -1] > 0, out, np.inf)


def frobenius_condition_number(sv: NDArray[Any]) -> NDArray[Any]:
    """``||J||_F ||J^-1||_F`` of a square matrix from its singular values.

    >>> float(frobenius_condition_number(np.array([1.0, 1.0])))
    2.0
    """
    sv = np.asarray(sv, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.sqrt(np.sum(sv**2, -1) * np.sum(1.0 / sv**2, -1))
    return np.where(sv[..., -1] > 0, out, np.inf)


def local_conditioning_index(cond: ArrayLike) -> NDArray[Any]:
    """LCI = ``1 / cond`` in ``[0, 1]`` (0 at a singularity, 1 isotropic)."""
    with np.errstate(divide="ignore"):
        return 1.0 / np.asarray(cond, dtype=float)


def manipulability(sv: NDArray[Any]) -> NDArray[Any]:
    """Yoshikawa's manipulability ``sqrt(det(J J^T)) = prod(sigma_i)``."""
    return np.prod(np.asarray(sv, dtype=float), axis=-1)


def global_conditioning_index(lci: NDArray[Any], mask: Optional[NDArray[Any]] = None) -> float:
    """GCI: mean LCI over the poses where ``mask`` is true (a discrete workspace average)."""
    lci = np.asarray(lci, dtype=float)
    mask = np.isfinite(lci) if mask is None else mask & np.isfinite(lci)
    return float(lci[mask].mean()) if mask.any() else float("nan")
