"""DHJ stage, transmission: motion/force transmission indices and singularity classes per pose.

From the screws the engines already build — the actuation rows ``G_a`` and the constraint rows
``G_c`` of ``G^T`` (wrenches ``[f; m]`` at the platform centre ``p``, reciprocal product
``$_T o $ = f . v + m . w``) — and each actuator's input joint (:class:`Actuation`), following
Wang, Wu & Liu, *Mech. Mach. Theory* 45 (2010) 1462-1476, per actuator ``i``:

* ``$_T,i``, the **transmission wrench**: where span(row ``i`` of ``G_a``, ``G_c``) holds a
  couple that ``G_c`` does not (a spherical limb), that unit couple ``m_i``
  (:func:`transmission_couples`); else the unit pure force ``[f_i; a_i x f_i]`` through the
  limb's platform joint ``B_i = p + a_i`` in that span, with ``f_i`` orthogonal to every pure
  force through ``B_i`` in span(``G_c``) (:func:`transmission_forces`);
* ``$_O,i``, the **output twist**: the null vector of ``[$_T,j (j != i); G_c]``;
* ``iti[i] = lambda_i``, the input transmission index, the power coefficient
  ``|$_T o $_I| / max`` with the input twist: ``|f_i . u_i|`` for a prismatic input (a couple:
  0); for a revolute one about ``u_i`` through ``A_i``, ``|m_i . u_i|`` for a couple and
  ``|u_i . ((B_i - A_i) x f_i)| / |u_i x (X_i - A_i)|`` for a force, ``X_i`` its pinned point,
  the point of its line nearest the crank tip ``C_i``;
* ``oti[i] = eta_i``, the power coefficient with ``$_O,i``: ``|f_i . v_B| / |v_B|``,
  ``v_B = v + w x a_i``, or ``|m_i . w| / |w|`` (0 where the null space is not
  one-dimensional, or the denominator is 0; NaN at a constraint singularity);
* ``lti = min_i min(lambda_i, eta_i)``.

Redundant actuation (``n_a > f``, Xie, Liu & Wang, *IJARS* 2012): sub-mechanism ``k`` makes
actuator ``k`` passive; ``oti[i] = max_{k != i} eta_i^(k)`` and
``lti = max_k min_{i != k} min(lambda_i, eta_i^(k))``. Lower mobility: ``G_c`` enters every
null space and nothing else.

``singularity`` is the first class that holds: ``constraint`` (rank ``G_c`` < ``6 - f``, tolerance
:data:`RANK_TOL_NULL`), ``direct`` (rank ``[$_T; G_c]`` < 6 at :data:`RANK_TOL_DIRECT`, or
``min eta`` < :data:`DIRECT_OTI`), ``inverse`` (``min lambda`` < :data:`INVERSE_ITI`), else
``none``. Ranks are unit-free: the moment
columns divided by the platform radius ``L``, rows normalised, singular values counted above
``tau sigma_1``. Every index is a ratio of reciprocal products: dimensionless, the same in m and
in mm.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.readonly import freeze_fields
from pm_dhj.core.spatial import line_wrench, moment_about, point_velocity
from pm_dhj.core.statuses import Singularity
from pm_dhj.kinematics.state import Actuation

RANK_TOL_DIRECT = 1e-8
"""Relative singular-value threshold of the ``direct`` test (as the ``singular`` test's)."""
RANK_TOL_NULL = 1e-4
"""Relative threshold of the ``G_c`` rank and of the output twists' null spaces: at folds and
constraint singularities the closure itself is only about sqrt(1e-10) accurate."""
INVERSE_ITI = 1e-4
"""Below this ``min lambda`` a pose is an ``inverse`` (type I) singularity."""
DIRECT_OTI = 1e-4
"""Below this ``min eta`` (or where ``[$_T; G_c]`` loses rank at :data:`RANK_TOL_DIRECT`) a
pose is a ``direct`` (type II) singularity: the same threshold as the inverse class, so a
pose given to a few digits next to a fold is classified as the fold it is next to."""
PURE_FORCE_TOL = 1e-6
"""Relative residual below which a wrench of span(``g_i``, ``G_c``) is a pure force through
``B_i``."""
CLASSES = tuple(Singularity)


@dataclass(frozen=True)
class Transmission:
    """Indices at N poses; NaN where an index is not defined (``problems`` says why)."""

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    iti: np.ndarray
    oti: np.ndarray
    lti: np.ndarray
    singularity: np.ndarray
    problems: list
    forces: Optional[np.ndarray] = None
    """The transmission forces ``f_i`` (N, n_a, 3), unit, NaN where undefined; where
    ``couples`` is True, the unit couple ``m_i`` instead."""
    couples: Optional[np.ndarray] = None
    """(N, n_a) True where the transmission wrench is a pure couple (a spherical limb)."""


def _scaled_rows(rows, length):
    """Wrench rows ``[f; m / L]`` (unit-free) with each row normalised (zero rows stay 0)."""
    scaled = np.array(rows, dtype=float)
    scaled[..., 3:] /= length[:, None, None]
    norm = np.sqrt(np.einsum("...i,...i->...", scaled, scaled))[..., None]
    return np.divide(scaled, norm, out=np.zeros_like(scaled), where=norm > 0)


def _least_squares_and_null(mc, rhs, floor=None):
    """Least-squares ``x`` of ``mc x = rhs`` (N, 3, c) and the null space of ``mc`` as
    columns (N, c, c) (zero columns where not null), from the eigenvectors of ``mc^T mc``
    (relative threshold ``PURE_FORCE_TOL`` on the singular values, relative to the largest
    or to ``floor`` (N,), the scale of the wrenches the columns come from, if larger)."""
    gram = np.swapaxes(mc, -1, -2) @ mc
    lam, vec = np.linalg.eigh(gram)
    top = lam[:, -1:] if floor is None else np.maximum(lam[:, -1:], floor[:, None] ** 2)
    keep = lam > PURE_FORCE_TOL**2 * np.maximum(top, 1e-300)
    inv = np.where(keep, 1.0 / np.where(keep, lam, 1.0), 0.0)
    proj = np.einsum("nij,nj->ni", np.swapaxes(mc, -1, -2), rhs)
    coef = np.einsum("nij,nj,nkj,nk->ni", vec, inv, vec, proj)
    return coef, vec * (~keep)[:, None, :]


def _orthogonal_to(f, columns, scale=None):
    """``f`` (N, 3) minus its projection on the span of ``columns`` (N, 3, k; zero columns
    ignored: below ``PURE_FORCE_TOL`` of ``scale`` (N,), the size of the wrenches they come
    from, where given — a null combination of dependent rows is round-off, not a direction)."""
    size = np.linalg.norm(columns, axis=1)
    if scale is None:
        used = size > 0
    else:
        used = size > PURE_FORCE_TOL * np.maximum(scale, 1e-300)[:, None]
    columns = np.where(used[:, None, :], columns, 0.0)
    if not used.any():
        return f
    gram = np.swapaxes(columns, -1, -2) @ columns + np.eye(columns.shape[-1]) * ~used[:, :, None]
    rhs = np.einsum("nik,ni->nk", columns, f)
    try:
        coef = np.linalg.solve(gram, rhs[..., None])[..., 0]
    except np.linalg.LinAlgError:  # parallel constraint forces: the least-norm projection
        coef = np.einsum("nki,ni->nk", np.linalg.pinv(columns), f)
    return f - np.einsum("nik,nk->ni", columns, coef)


def transmission_couples(ga: NDArray[Any], gc: NDArray[Any], length: NDArray[Any]) -> NDArray[Any]:
    """The unit transmission couples ``m_i`` (N, n_a, 3) where span(row ``i`` of ``G_a``,
    ``G_c``) holds a pure couple that ``G_c`` alone does not (NaN elsewhere).

    A spherical limb (every axis through one point ``O``) transmits a torque about ``O``: its
    transmission wrench is a couple, defined up to the constraint forces through ``O``. The
    couple is ``g_i + x G_c`` with the force part cancelled by least squares, made orthogonal
    to the couples that ``G_c`` holds (the null space of its force parts)."""
    n, n_a = ga.shape[:2]
    couples = np.full((n, n_a, 3), np.nan)
    if not gc.shape[1]:
        return couples
    scale = length[:, None]
    c_f, c_m = gc[..., :3], gc[..., 3:] / scale[:, None]  # unit-free moments
    mf = np.swapaxes(c_f, -1, -2)  # (N, 3, c): force parts as columns
    # round-off forces of couples (1e-17) are zero: the threshold is relative to the rows
    floor = np.max(np.sqrt(np.sum(c_f**2, -1) + np.sum(c_m**2, -1)), axis=-1)
    for i in range(n_a):
        g_f, g_m = ga[:, i, :3], ga[:, i, 3:] / scale
        coef, null = _least_squares_and_null(mf, -g_f, floor)
        residual = np.einsum("nij,nj->ni", mf, coef) + g_f
        m = g_m + np.einsum("nj,nji->ni", coef, c_m)
        m = _orthogonal_to(m, np.einsum("nji,njk->nik", c_m, null), floor)
        size = np.linalg.norm(m, axis=-1)
        whole = np.sqrt(np.einsum("ni,ni->n", g_f, g_f) + np.einsum("ni,ni->n", g_m, g_m))
        ok = (np.linalg.norm(residual, axis=-1) <= PURE_FORCE_TOL * np.maximum(whole, 1e-300)) & (
            size > PURE_FORCE_TOL * np.maximum(whole, 1e-300)
        )
        couples[ok, i] = m[ok] / size[ok, None]
    return couples


def transmission_forces(
    ga: NDArray[Any], gc: NDArray[Any], anchor: NDArray[Any], length: NDArray[Any]
) -> NDArray[Any]:
    """The unit transmission forces ``f_i`` (N, n_a, 3) (NaN where none or not unique).

    For each actuator the particular pure force through ``B_i``, ``g_i + x G_c`` with the
    moment about ``B_i`` cancelled by least squares, then made orthogonal to the pure forces
    through ``B_i`` that ``G_c`` holds (the null space of its moments about ``B_i``)."""
    n, n_a = ga.shape[:2]
    forces = np.full((n, n_a, 3), np.nan)
    scale = length[:, None]
    for i in range(n_a):
        a = anchor[:, i]
        g_f, g_m = ga[:, i, :3], ga[:, i, 3:]
        rhs = -moment_about(g_f, g_m, a) / scale  # moment of g_i about B_i, unit-free
        f = g_f.copy()
        if gc.shape[1]:
            c_f, c_m = gc[..., :3], gc[..., 3:]
            mc = np.swapaxes(moment_about(c_f, c_m, a[:, None]) / scale[:, None], -1, -2)
            coef, null = _least_squares_and_null(mc, rhs)
            residual = np.einsum("nij,nj->ni", mc, coef) - rhs
            f = g_f + np.einsum("nj,nji->ni", coef, c_f)
            rows = np.sqrt(np.sum(c_f**2, -1) + np.sum((c_m / scale[:, None]) ** 2, -1))
            f = _orthogonal_to(f, np.einsum("nji,njk->nik", c_f, null), rows.max(-1))
        else:
            residual = rhs
        size = np.linalg.norm(f, axis=-1)
        exists = np.linalg.norm(residual, axis=-1) <= PURE_FORCE_TOL * np.maximum(
            1.0, np.linalg.norm(ga[:, i], axis=-1)
        )
        ok = exists & (size > PURE_FORCE_TOL * np.maximum(np.linalg.norm(g_f, axis=-1), 1e-300))
        with np.errstate(divide="ignore", invalid="ignore"):
            forces[ok, i] = f[ok] / size[ok, None]
    return forces


def _null_twist(rows, length):
    """The null vector of wrench rows (N, 5, 6) as ``(v, w)`` and whether it is unique (rank 5
    at :data:`RANK_TOL_NULL`, unit-free)."""
    scaled = _scaled_rows(rows, length)
    _, sv, vh = np.linalg.svd(scaled, full_matrices=True)
    rank = np.sum(sv > RANK_TOL_NULL * np.maximum(sv[..., :1], 1e-300), axis=-1)
    twist = vh[:, -1]  # [v; L w] in scaled coordinates
    return twist[:, :3], twist[:, 3:] / length[:, None], rank == 5


def _unit_free_inverse(scaled):
    """``(inverse, sigma_min / sigma_max)`` of square unit-free matrices (N, 6, 6) with
    normalised rows: the inverse by LU (exactly singular ones: zeros), the ratio from
    Frobenius bounds (``1 <= sigma_1 <= sqrt(6)``, ``1/|M^-1|_F <= sigma_6 <= sqrt(6)/|M^-1|_F``),
    refined by an SVD only where the bounds straddle one of the thresholds used."""
    n = scaled.shape[0]
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # nearly singular: inf
        try:
            inverse, exact = np.linalg.inv(scaled), np.zeros(n, dtype=bool)
        except np.linalg.LinAlgError:  # an exactly singular one in the batch: LU per pose
            exact = ~(np.abs(np.linalg.det(scaled)) > 0)
            inverse = np.zeros_like(scaled)
            inverse[~exact] = np.linalg.inv(scaled[~exact])
        norm = np.sqrt(np.einsum("nij,nij->n", inverse, inverse))
    exact |= ~np.isfinite(norm)
    inverse[exact] = 0.0
    with np.errstate(divide="ignore"):
        low, high = 1.0 / (np.sqrt(6.0) * norm), np.sqrt(6.0) / norm
    ratio = np.where(exact, 0.0, np.sqrt(low * high))
    undecided = np.zeros(n, dtype=bool)
    for tau in (RANK_TOL_NULL, RANK_TOL_DIRECT):
        undecided |= ~exact & (low < tau) & (high >= tau)
    if undecided.any():
        sv = np.linalg.svd(scaled[undecided], compute_uv=False)
        ratio[undecided] = sv[:, -1] / np.maximum(sv[:, 0], 1e-300)
    return inverse, ratio


def _output_twists(rows, length):
    """The output twists of a square set of wrench rows (N, 6, 6): for each row ``i`` the
    null vector of the other five, ``(v, w)`` (N, 6, 3) and ``unique`` (N, 6), and
    ``(sigma_6 / sigma_1 (N,), the unit-free rows (N, 6, 6))``.

    Where ``sigma_6 >= RANK_TOL_NULL sigma_1`` every five rows have rank 5 (interlacing) and
    the null vectors are the columns of the inverse (one batched solve for all rows, =
    ``J_a``'s columns); elsewhere each one comes from an SVD."""
    scaled = _scaled_rows(rows, length)
    inverse, ratio = _unit_free_inverse(scaled)
    regular = ratio >= RANK_TOL_NULL
    v = np.swapaxes(inverse[:, :3], -1, -2)  # columns: scaled twists [v; L w]
    w = np.swapaxes(inverse[:, 3:], -1, -2) / length[:, None, None]
    unique = np.repeat(regular[:, None], 6, axis=1)
    odd = np.flatnonzero(~regular)
    if odd.size:  # one batch: the five other rows of each row i (axis 1) at each odd pose
        others = np.array([[j for j in range(6) if j != i] for i in range(6)])
        fives = rows[odd][:, others]  # (n_odd, 6, 5, 6)
        v_o, w_o, u_o = _null_twist(fives.reshape(-1, 5, 6), np.repeat(length[odd], 6))
        v[odd], w[odd] = v_o.reshape(-1, 6, 3), w_o.reshape(-1, 6, 3)
        unique[odd] = u_o.reshape(-1, 6)
    return v, w, unique, (ratio, scaled)


def _eta_of(v, w, unique, force, anchor, couple):
    """The output transmission index: the power coefficient of the transmission wrench with
    the output twist ``[v; w]``. A force ``f`` through ``B``: ``|f . v_B| / |v_B|``,
    ``v_B = v + w x a``; a couple ``m``: ``|m . w| / |w|`` (0 where not unique, or the
    denominator is 0)."""
    v_b = point_velocity(v, w, anchor)
    with np.errstate(divide="ignore", invalid="ignore"):
        speed = np.sqrt(np.einsum("...i,...i->...", v_b, v_b))
        eta_f = np.abs(np.einsum("...i,...i->...", force, v_b)) / speed
        spin = np.sqrt(np.einsum("...i,...i->...", w, w))
        eta_c = np.abs(np.einsum("...i,...i->...", force, w)) / spin
    eta = np.where(couple, eta_c, eta_f)
    return np.where(unique & (np.where(couple, spin, speed) > 0), eta, 0.0)


def _lambda(actuation, forces, couple, centre):
    """``lambda_i`` (N, n_a), the power coefficient of the transmission wrench with the input
    twist: ``|$_T o $_I| / max``.

    * Prismatic input along ``u``: ``|f . u|`` (a couple does no work on it: 0).
    * Revolute input about ``u`` through ``A``: for a couple ``|m . u|``; for a force ``f``
      along the line through ``B``, the moment ``|u . ((B - A) x f)|`` divided by its
      maximum over the force's directions, ``|u x (X - A)|``, with ``X`` the force's pinned
      point: the point of its line nearest the crank tip ``C`` (``C`` itself where the line
      passes through it, as along a Delta's rod)."""
    u = actuation.axis
    prismatic = np.abs(np.einsum("...i,...i->...", forces, u))
    prismatic = np.where(couple, 0.0, prismatic)
    if actuation.prismatic.all():
        return prismatic
    point = centre[:, None, :] + actuation.anchor  # B_i
    to_b = point - actuation.origin
    moment = np.abs(np.einsum("...i,...i->...", u, np.cross(to_b, forces)))
    tip = actuation.tip
    along = np.einsum("...i,...i->...", tip - point, forces)
    pinned = point + along[..., None] * forces  # the line's point nearest C_i
    lever = np.cross(u, pinned - actuation.origin)
    radius = np.sqrt(np.einsum("...i,...i->...", lever, lever))
    crank = np.sqrt(
        np.einsum(
            "...i,...i->...",
            np.cross(u, tip - actuation.origin),
            np.cross(u, tip - actuation.origin),
        )
    )
    with np.errstate(divide="ignore", invalid="ignore"):
        revolute = moment / radius
        revolute = np.where((radius > 0) & (crank > 0), revolute, np.nan)
    revolute = np.where(couple, np.abs(np.einsum("...i,...i->...", forces, u)), revolute)
    return np.where(actuation.prismatic[None, :], prismatic, revolute)


def transmission(
    gt: NDArray[Any],
    n_actuated: int,
    actuation: Actuation,
    length: NDArray[Any],
    reachable: NDArray[Any],
) -> Transmission:
    """:class:`Transmission` of ``G^T`` (N, n_a + c, 6) with the engine's :class:`Actuation`;
    ``length`` (N,) the platform radius (unit-free ranks)."""
    n = gt.shape[0]
    centre = np.zeros((n, 3)) if actuation.centre is None else actuation.centre
    centre = np.where(reachable[:, None] & np.isfinite(centre), centre, 0.0)
    ga, gc = gt[:, :n_actuated], gt[:, n_actuated:]
    f_dof = 6 - gc.shape[1]
    anchor = np.where(reachable[:, None, None], actuation.anchor, 0.0)
    couple = np.zeros((n, n_actuated), dtype=bool)
    if actuation.force is not None:  # a closed form's legs and rods
        forces = np.where(reachable[:, None, None], actuation.force, np.nan)
    else:
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            couples = transmission_couples(np.nan_to_num(ga), np.nan_to_num(gc), length)
            forces = transmission_forces(ga, gc, anchor, length)
        couple = np.all(np.isfinite(couples), axis=-1)
        forces = np.where(couple[..., None], couples, forces)
    defined = np.all(np.isfinite(forces), axis=-1)
    known = np.where(defined[..., None], forces, 0.0)
    wrench = line_wrench(known, anchor)
    wrench = np.where(
        couple[..., None], np.concatenate([0.0 * known, known * length[:, None, None]], -1), wrench
    )
    wrench = np.where(defined[..., None], wrench, ga)  # rank tests: G_a's row where undefined
    with np.errstate(invalid="ignore"):
        lam = np.where(defined, _lambda(actuation, known, couple, centre), np.nan)
    # an actuation row that is not finite: the input twist is reciprocal to the transmission
    # wrench (a closed form's 1/0 at an exact inverse singularity): ITI 0
    lam = np.where(np.all(np.isfinite(ga), axis=-1), lam, 0.0)
    wrench = np.where(np.isfinite(wrench), wrench, 0.0)
    oti, lti, square = _output_indices(
        wrench, gc, length, known, anchor, couple, lam, n_actuated, f_dof
    )
    oti = np.where(defined, oti, np.nan)
    singularity = _classes(gc, wrench, length, lam, oti, f_dof, square)
    # G_c loses rank: the output twists are not unique, so OTI and LTI are not defined there
    # (ITI, from the transmission wrench and the input joint alone, stays)
    constrained = singularity == Singularity.CONSTRAINT
    oti[constrained] = np.nan
    lti[constrained] = np.nan
    problems = _problems(defined, lam, singularity, reachable)
    bad = ~reachable
    for array in (lam, oti):
        array[bad] = np.nan
    lti[bad] = np.nan
    singularity[bad] = Singularity.NONE
    return Transmission(lam, oti, lti, singularity, problems, forces, couple)


def _output_indices(wrench, gc, length, forces, anchor, couple, lam, n_a, f_dof):
    """``oti`` (N, n_a) and ``lti`` (N,), with the sub-mechanisms of redundant actuation
    (``forces``: finite, 0 where undefined); also ``(sigma_6 / sigma_1, unit-free rows)`` of
    ``[$_T; G_c]`` where it is square (else None)."""
    n = wrench.shape[0]
    if n_a <= f_dof:
        v, w, unique, square = _output_twists(np.concatenate([wrench, gc], 1), length)
        eta = _eta_of(v[:, :n_a], w[:, :n_a], unique[:, :n_a], forces, anchor, couple)
        with np.errstate(invalid="ignore"):
            return eta, np.min(np.minimum(lam, eta), axis=-1), square
    eta_k = np.full((n, n_a, n_a), np.nan)  # [k, i]: actuator k passive
    for k in range(n_a):
        active = [j for j in range(n_a) if j != k]
        v, w, unique, _ = _output_twists(np.concatenate([wrench[:, active], gc], 1), length)
        eta_k[:, k, active] = _eta_of(
            v[:, : len(active)],
            w[:, : len(active)],
            unique[:, : len(active)],
            forces[:, active],
            anchor[:, active],
            couple[:, active],
        )
    with np.errstate(invalid="ignore"):
        oti = np.nanmax(np.where(np.isnan(eta_k), -np.inf, eta_k), axis=1)
        per_sub = np.nanmin(
            np.where(np.isnan(eta_k), np.inf, np.minimum(lam[:, None, :], eta_k)), axis=-1
        )
        return oti, np.max(per_sub, axis=-1), None


def _classes(gc, wrench, length, lam, oti, f_dof, square=None):
    """The singularity class per pose (module docstring). ``square``: ``(sigma_6 / sigma_1,
    unit-free rows)`` of the square ``[$_T; G_c]`` when the caller has them."""
    n = wrench.shape[0]
    rows_gc = None
    out = np.full(n, Singularity.NONE, dtype=object)
    with np.errstate(invalid="ignore"):
        inverse = np.nanmin(np.where(np.isnan(lam), np.inf, lam), axis=-1) < INVERSE_ITI
    if square is None:  # redundant actuation: the full matrix is not square
        sv = np.linalg.svd(_scaled_rows(np.concatenate([wrench, gc], 1), length), compute_uv=False)
        ratio = sv[:, 5] / np.maximum(sv[:, 0], 1e-300)
    else:
        ratio, scaled = square
        rows_gc = scaled[:, wrench.shape[1] :]
    direct = ~(ratio >= RANK_TOL_DIRECT)
    with np.errstate(invalid="ignore"):  # the actuators lose control: an OTI vanishes
        direct |= np.nanmin(np.where(np.isnan(oti), np.inf, oti), axis=-1) < DIRECT_OTI
    constraint = np.zeros(n, dtype=bool)
    if gc.shape[1]:
        rows = _scaled_rows(gc, length) if rows_gc is None else rows_gc
        eig = np.linalg.eigvalsh(rows @ np.swapaxes(rows, -1, -2))  # squared singular values
        rank = np.sum(eig > RANK_TOL_NULL**2 * np.maximum(eig[:, -1:], 1e-300), axis=-1)
        constraint = rank < 6 - f_dof
    out[inverse] = Singularity.INVERSE
    out[direct] = Singularity.DIRECT
    out[constraint] = Singularity.CONSTRAINT
    return out


def _problems(defined, lam, singularity, reachable):
    problems = [""] * len(singularity)
    crank = defined & np.isnan(lam)
    for k in np.flatnonzero(reachable & (~defined | crank).any(axis=-1)):
        missing = [str(i + 1) for i in np.flatnonzero(~defined[k])]
        tips = [str(i + 1) for i in np.flatnonzero(crank[k])]
        text = []
        if missing:
            text.append(
                f"actuators {', '.join(missing)}: no unique pure force through the limb's "
                "platform joint in span(G_a row, G_c): no transmission wrench"
            )
        if tips:
            text.append(f"actuators {', '.join(tips)}: the crank tip lies on the input axis")
        problems[k] = "; ".join(text)
    for k in np.flatnonzero(reachable & (singularity == Singularity.CONSTRAINT)):
        undefined = (
            "constraint singularity: G_c loses rank, so the output twists are not unique: "
            "OTI and LTI are not defined"
        )
        problems[k] = "; ".join(t for t in (problems[k], undefined) if t)
    return problems


__all__ = [
    "Actuation",
    "CLASSES",
    "DIRECT_OTI",
    "INVERSE_ITI",
    "RANK_TOL_DIRECT",
    "RANK_TOL_NULL",
    "Transmission",
    "transmission",
    "transmission_couples",
    "transmission_forces",
]
