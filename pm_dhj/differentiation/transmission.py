"""Sensitivity stage, transmission: the first derivative of the LTI.

``lti = min_i min(lambda_i, eta_i)`` (:mod:`pm_dhj.dhj.transmission`, Wang, Wu & Liu 2010)
is differentiated through the same loop tangent as ``J_a``, from an intrinsic form of the
transmission wrench that needs no derivative of ``G^T``.

With ``G^T J_a = [I; 0]`` (the actuation rows reciprocal to ``J_a``'s columns, the constraint
rows to every permitted twist), span(row ``i`` of ``G_a``, ``G_c``) is the set of wrenches
reciprocal to ``J_a``'s columns ``j != i``. A pure force ``f`` through ``B_i = p + a_i`` has
the reciprocal product ``f . v_B`` with a twist ``[v; w]`` (``v_B = v + w x a_i``), so with
``V_i = [v_1 + w_1 x a_i, ..., v_f + w_f x a_i]`` (3, f), the velocities of ``B_i`` under each
actuator's unit rate:

* the pure forces through ``B_i`` in span(``g_i``, ``G_c``) are ``span(V_i, j != i)^⊥``, those
  in span(``G_c``) are ``span(V_i)^⊥``, so the transmission force (orthogonal to the latter) is
  ``f_i = (I - P_i) V_i e_i`` normalised, ``P_i`` the orthogonal projector onto the columns
  ``j != i`` (rank one less than ``V_i``'s, else there is no transmission force);
* the output twist ``$_O,i`` is ``J_a``'s column ``i`` (the null vector of the other
  transmission wrenches and ``G_c``), so ``eta_i = |f_i . V_i e_i| / |V_i e_i| =
  |(I - P_i) V_i e_i| / |V_i e_i|``;
* ``lambda_i`` is ``|f_i . u_i|`` (prismatic input) or ``|u_i . ((B_i - A_i) x f_i)| /
  |u_i x (X_i - A_i)|`` (revolute, ``X_i`` the point of the force's line nearest the crank
  tip), as in :func:`pm_dhj.dhj.transmission._lambda`.

Every quantity is then differentiated in closed form: ``dV_i`` from ``dJ_a`` and ``da_i``,
the projector at constant rank ``dP = (I - P) dA A^+ + ((I - P) dA A^+)^T``, the points and
axes with their bodies' twists along the direction. The values are checked against the
engine's ITI and OTI at the pose: where they differ (a couple, a limb whose intrinsic form
does not hold) the derivative is NaN with a reason, never a number. At a tie of the minimum,
or an index at 0 (a kink of ``|.|``), it is NaN with a reason.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Optional, Sequence

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.spatial import skew
from pm_dhj.differentiation.loops import Direction, LoopDifferential
from pm_dhj.kinematics.actuation import actuation_layout

if TYPE_CHECKING:  # annotations only
    from pm_dhj.dhj.transmission import Transmission
    from pm_dhj.model.closed_loop import ClosedLoopModel

TIE_TOL = 1e-9
"""Gap (indices are in [0, 1]) below which two terms of the minimum count as tied."""
MATCH_TOL = 1e-7
"""Agreement required between the intrinsic ITI / OTI and the engine's at the pose."""
RANK_LOW, RANK_HIGH = 1e-9, 1e-5
"""Relative singular values below ``RANK_LOW`` are zero, above ``RANK_HIGH`` count; one in
between makes the rank of ``V_i`` ambiguous (a derivative there would be meaningless)."""


def _unit(
    x: NDArray[np.float64], dx: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    n = float(np.linalg.norm(x))
    xh = x / n
    return xh, (dx - np.outer(dx @ xh, xh)) / n, n


def _rank(matrix: NDArray[np.float64], scale: float) -> tuple[int, bool]:
    """``(rank, clear)`` of a (3, m) matrix, relative to ``scale``."""
    if matrix.shape[1] == 0:
        return 0, True
    sv = np.linalg.svd(matrix, compute_uv=False) / max(scale, 1e-300)
    return int(np.sum(sv > RANK_HIGH)), bool(np.all((sv > RANK_HIGH) | (sv < RANK_LOW)))


def _projector(
    a: NDArray[np.float64], da: NDArray[np.float64], rank: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The orthogonal projector onto range(``a``) (3, m) of rank ``rank`` and its derivatives
    (k, 3, 3) along ``da`` (k, 3, m), at constant rank."""
    if rank == 0:
        return np.zeros((3, 3)), np.zeros((da.shape[0], 3, 3))
    u, sv, vt = np.linalg.svd(a, full_matrices=False)
    u, sv, vt = u[:, :rank], sv[:rank], vt[:rank]
    p = u @ u.T
    pinv = vt.T @ np.diag(1.0 / sv) @ u.T
    half = (np.eye(3) - p) @ da @ pinv
    return p, half + np.swapaxes(half, -1, -2)


def lti_derivative(
    clm: ClosedLoopModel,
    diff: LoopDifferential,
    ja: NDArray[np.float64],
    dja: NDArray[np.float64],
    directions: Sequence[Direction],
    transmission: Optional[Transmission],
    i: int,
) -> tuple[float, NDArray[np.float64], str]:
    """``(lti, d lti (k,), reason)`` at pose ``i`` of the engine's ``transmission``: the
    derivative along each of ``directions`` (``dja`` (k, 6, f) the derivatives of ``ja``);
    NaN with a reason where it is not defined (module docstring)."""
    k = len(directions)
    nan = np.full(k, np.nan)
    if transmission is None:
        return float("nan"), nan, "no transmission indices (the limbs do not decompose)"
    value = float(transmission.lti[i])
    if not np.isfinite(value):
        return value, nan, f"the LTI is not defined here: {transmission.problems[i]}"
    if transmission.couples is not None and np.any(transmission.couples[i]):
        return value, nan, "a transmission wrench is a couple (a spherical limb): its " \
            "derivative is not implemented"
    layout = actuation_layout(clm.mechanism)
    data = diff.data
    p = diff.centre
    motions = [diff.motion_of(d)[1] for d in directions]
    dp = np.array([m(diff.platform_joint, p) for m in motions])
    terms, grads = [], []
    for a_index, (jid, local, prismatic, after, (side, placement)) in enumerate(layout):
        b = data.oMi[side].act(np.asarray(placement.translation, float))
        a = b - p
        limb = clm.limbs[a_index]
        key = () if limb.loop_index is None else ("loop", limb.loop_index, limb.platform_side + 1)
        db = np.array([m(side, b) + m.shift(key) for m in motions])
        da = db - dp
        vel = ja[:3] - skew(a) @ ja[3:]  # (3, f): velocities of B_i per actuator rate
        dvel = dja[:, :3] - skew(a) @ dja[:, 3:] - skew(da) @ ja[3:][None]
        others = np.delete(vel, a_index, axis=1)
        scale = float(np.max(np.linalg.norm(vel, axis=0)))
        (r_all, clear_all), (r_other, clear_other) = _rank(vel, scale), _rank(others, scale)
        if not (clear_all and clear_other) or r_all - r_other != 1:
            return value, nan, (
                f"actuator {a_index + 1}: the velocities of its platform joint do not give one "
                "transmission force (rank change): no derivative"
            )
        proj, dproj = _projector(others, np.delete(dvel, a_index, axis=2), r_other)
        v, dv = vel[:, a_index], dvel[:, :, a_index]
        g = v - proj @ v
        dg = -dproj @ v + dv - dv @ proj.T
        fh, dfh, gn = _unit(g, dg)
        vh, _, vn = _unit(v, dv)
        eta = gn / vn
        deta = (dg @ fh) / vn - gn * (dv @ vh) / vn**2
        axis = data.oMi[jid].rotation @ local
        daxis = np.array([np.cross(m.body(jid)[3:], axis) for m in motions])
        if prismatic:
            dot = float(fh @ axis)
            lam, dlam = abs(dot), np.sign(dot) * (dfh @ axis + daxis @ fh)
        else:
            if after is None:
                return value, nan, f"actuator {a_index + 1}: a revolute input without a crank tip"
            origin, tip = data.oMi[jid].translation, data.oMi[after].translation
            dorigin = np.array([m(jid, origin) for m in motions])
            dtip = np.array([m(after, tip) for m in motions])
            r, dr = b - origin, db - dorigin
            moment = float(axis @ np.cross(r, fh))
            dmoment = (np.einsum("kj,j->k", daxis, np.cross(r, fh))
                       + np.einsum("j,kj->k", axis, np.cross(dr, fh))
                       + np.einsum("j,kj->k", axis, np.cross(r, dfh)))
            t = float((tip - b) @ fh)
            dt = (dtip - db) @ fh + dfh @ (tip - b)
            x, dx = b + t * fh, db + np.outer(dt, fh) + t * dfh
            lever = np.cross(axis, x - origin)
            dlever = np.cross(daxis, x - origin) + np.cross(axis, dx - dorigin)
            radius = float(np.linalg.norm(lever))
            if radius <= 0:
                return value, nan, f"actuator {a_index + 1}: the force's line meets the input axis"
            lam = abs(moment) / radius
            dlam = np.sign(moment) * dmoment / radius - abs(moment) * (dlever @ lever) / radius**3
        engine_iti, engine_oti = transmission.iti[i][a_index], transmission.oti[i][a_index]
        if not (abs(lam - engine_iti) <= MATCH_TOL and abs(eta - engine_oti) <= MATCH_TOL):
            return value, nan, (
                f"actuator {a_index + 1}: the intrinsic transmission indices ({lam:.9g}, "
                f"{eta:.9g}) differ from the engine's ({engine_iti:.9g}, {engine_oti:.9g}): "
                "no derivative"
            )
        terms += [lam, eta]
        grads += [dlam, deta]
    order = np.argsort(terms)
    low = float(terms[order[0]])
    if abs(low - value) > MATCH_TOL:
        return value, nan, "the intrinsic LTI differs from the engine's: no derivative"
    if low < TIE_TOL:
        return value, nan, "the LTI is 0 (a singularity): |.| has a kink there"
    if len(order) > 1 and terms[order[1]] - low < TIE_TOL:
        tied = sorted({int(j) // 2 + 1 for j in order if terms[j] - low < TIE_TOL})
        return value, nan, (
            f"the LTI's minimum is attained by more than one term (actuators {tied}): it has "
            "a kink there"
        )
    return value, np.asarray(grads[order[0]], float), ""


__all__ = ["MATCH_TOL", "TIE_TOL", "lti_derivative"]
