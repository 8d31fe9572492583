"""Sensitivity stage, projection: derivatives of ``S``, ``V_p``, ``J_dh`` and the indices.

First derivatives of ``J_dh = S V_p J_a`` (seed eq. jdh) and of its singular values and
indices, given those of ``J_a`` and of the platform points.

The singular-value derivative is ``dσ_i = u_iᵀ dJ v_i``; it exists where ``σ_i`` is simple.
At a repeated singular value (relative gap below :data:`GAP_TOL`) the affected derivatives are
NaN with a reason, never a number.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Union

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.spatial import point_velocity_matrix, skew
from pm_dhj.dhj.selection import ZERO_TOL, SelectionSpec, check_selection, column_scale

if TYPE_CHECKING:  # annotations only
    from pm_dhj.core.conventions import MotionType

GAP_TOL = 1e-8
"""Relative gap ``|σ_i - σ_j| / σ_1`` below which singular values count as repeated."""

INDICES = ("Jdh", "singular_values_Jdh", "cond_Jdh", "lci_Jdh", "cond_fro_Jdh",
           "manipulability_Jdh", "lti")
"""Everything :func:`pm_dhj.sensitivity` differentiates (``Jdh``: its entries)."""


def _pinv_derivative(m: NDArray[np.float64], dm: NDArray[np.float64]) -> NDArray[np.float64]:
    """``d(M^+)`` for ``dM`` at constant rank (Golub & Pereyra 1973)."""
    p = np.linalg.pinv(m, rcond=1e-12)
    left = np.eye(m.shape[1]) - p @ m
    right = np.eye(m.shape[0]) - m @ p
    return -p @ dm @ p + p @ p.T @ dm.T @ right + left @ dm.T @ p.T @ p


def selection_and_derivative(
    spec: Union[str, SelectionSpec],
    a: NDArray[np.float64],
    da: NDArray[np.float64],
    motion: MotionType,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``S`` (f, 3m) at offsets ``a`` (m, 3) and its derivatives (k, f, 3m) along ``da``
    (k, m, 3): a virtual point's weights are the minimum-norm solution of ``M λ = e_1``
    (sum 1, dependent columns 0), differentiated as a pseudo-inverse."""
    spec = check_selection(spec, a.shape[0], motion)
    k, m = da.shape[0], a.shape[0]
    S = np.zeros((len(spec.rows), 3 * m))
    dS = np.zeros((k, len(spec.rows), 3 * m))
    scale = column_scale(a[None])[0]
    dependent = list(motion.dependent)
    for r, row in enumerate(spec.rows):
        for term in row:
            pts = list(term.points)
            if len(pts) == 1:
                S[r, 3 * pts[0] + term.direction] += term.coefficient
                continue
            lam, dlam = _weights(a[pts], da[:, pts], term.direction, dependent, scale)
            for i, p in enumerate(pts):
                S[r, 3 * p + term.direction] += term.coefficient * lam[i]
                dS[:, r, 3 * p + term.direction] += term.coefficient * dlam[:, i]
    return S, dS


def _weights(a, da, direction, dependent, scale):
    rows = np.concatenate([np.broadcast_to(np.eye(3), (len(a), 3, 3)), -skew(a)], axis=-1)
    drows = np.concatenate([np.zeros((da.shape[0], len(a), 3, 3)), -skew(da)], axis=-1)
    coeffs = rows[:, direction, :][:, dependent]  # (n, dep)
    dcoeffs = drows[:, :, direction, :][..., dependent]  # (k, n, dep)
    size = np.max(np.abs(coeffs * scale[dependent]), axis=0)
    keep = size > ZERO_TOL
    system = np.concatenate([np.ones((1, len(a))), coeffs[:, keep].T])
    dsystem = np.concatenate([np.zeros((da.shape[0], 1, len(a))),
                              np.swapaxes(dcoeffs[..., keep], -1, -2)], axis=1)
    rhs = np.zeros(len(system))
    rhs[0] = 1.0
    lam = np.linalg.pinv(system, rcond=1e-12) @ rhs
    dlam = np.array([_pinv_derivative(system, d) @ rhs for d in dsystem])
    return lam, dlam.reshape(da.shape[0], len(a))


def jdh_and_derivative(
    spec: Union[str, SelectionSpec],
    motion: MotionType,
    a: NDArray[np.float64],
    da: NDArray[np.float64],
    ja: NDArray[np.float64],
    dja: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``J_dh = S V_p J_a`` (seed eq. jdh) and its derivatives (k, f, f)."""
    S, dS = selection_and_derivative(spec, a, da, motion)
    vp = point_velocity_matrix(a)
    dvp = np.zeros((da.shape[0],) + vp.shape)
    for i in range(a.shape[0]):
        dvp[:, 3 * i : 3 * i + 3, 3:] = -skew(da[:, i])
    jdh = S @ vp @ ja
    djdh = dS @ vp @ ja + S @ dvp @ ja + S @ vp @ dja
    return jdh, djdh


def index_derivatives(
    jdh: NDArray[np.float64], djdh: NDArray[np.float64]
) -> tuple[
    dict[str, Union[float, NDArray[np.float64]]], dict[str, NDArray[np.float64]], dict[str, str]
]:
    """Values, derivatives (per direction) and reasons (where NaN) of the indices of
    ``J_dh`` from its derivatives ``djdh`` (k, f, f)."""
    k = djdh.shape[0]
    u, sv, vt = np.linalg.svd(jdh)
    n = len(sv)
    dsv = np.einsum("ia,kij,ja->ka", u[:, :n], djdh, vt.T[:, :n])
    reasons: dict[str, str] = {}
    gaps = np.abs(np.diff(sv)) < GAP_TOL * sv[0]
    repeated = np.zeros(n, dtype=bool)
    repeated[:-1] |= gaps
    repeated[1:] |= gaps
    if repeated.any():
        dsv[:, repeated] = np.nan
        reasons["singular_values_Jdh"] = (
            f"singular values {np.flatnonzero(repeated) + 1} of J_dh are repeated (relative gap "
            f"< {GAP_TOL:g}): they are not differentiable there"
        )
    s1, sn = sv[0], sv[-1]
    cond = s1 / sn
    values: dict[str, Union[float, NDArray[np.float64]]] = {
        "Jdh": jdh, "singular_values_Jdh": sv, "cond_Jdh": cond, "lci_Jdh": 1.0 / cond}
    grads: dict[str, NDArray[np.float64]] = {"Jdh": djdh, "singular_values_Jdh": dsv}
    grads["cond_Jdh"] = (dsv[:, 0] * sn - s1 * dsv[:, -1]) / sn**2
    grads["lci_Jdh"] = (dsv[:, -1] * s1 - sn * dsv[:, 0]) / s1**2
    if repeated[0] or repeated[-1]:
        why = "the largest or smallest singular value of J_dh is repeated: cond is not " \
              "differentiable there (a kink of the max/min)"
        reasons["cond_Jdh"] = reasons["lci_Jdh"] = why
    fro = np.sqrt(np.sum(sv**2) * np.sum(1.0 / sv**2))
    values["cond_fro_Jdh"] = fro
    square = jdh.shape[0] == jdh.shape[1]
    if square:
        inv = np.linalg.inv(jdh)
        dinv = -inv @ djdh @ inv
        a2, b2 = np.sum(jdh**2), np.sum(inv**2)
        da2 = 2 * np.einsum("ij,kij->k", jdh, djdh)
        db2 = 2 * np.einsum("ij,kij->k", inv, dinv)
        grads["cond_fro_Jdh"] = (da2 * b2 + a2 * db2) / (2 * fro)
        values["manipulability_Jdh"] = float(np.prod(sv))
        # d|det J| = |det J| tr(J^-1 dJ): smooth even at repeated singular values
        grads["manipulability_Jdh"] = np.prod(sv) * np.einsum("ij,kji->k", inv, djdh)
    else:
        values["manipulability_Jdh"] = float(np.prod(sv))
        grads["manipulability_Jdh"] = np.prod(sv) * np.sum(dsv / sv, axis=1)
        grads["cond_fro_Jdh"] = np.full(k, np.nan)
        reasons["cond_fro_Jdh"] = "J_dh is not square (redundant actuation)"
    return values, grads, reasons


__all__ = ["GAP_TOL", "INDICES", "index_derivatives", "jdh_and_derivative",
           "selection_and_derivative"]
