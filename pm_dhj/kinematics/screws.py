"""Kinematics stage, generic screw layer: ``G_a`` / ``G_c`` from Pinocchio's joint screws.

For every limb (the chain of joints from the base to a loop that closes onto the platform),
the limb's twist system is its joints' unit twists (world axes, referred to the platform
centre) plus the closure's (a spherical loop adds the three rotations about its centre; a
rigid loop adds none). Then (seed eq. irk_std):

* constraint wrenches = the wrenches reciprocal to every twist of the limb, expressed as unit
  forces (or unit couples where no force is reciprocal), sign: largest force component > 0;
* actuation wrench = reciprocal to every passive twist, scaled to unit reciprocal product with
  the actuated joint's twist, and made orthogonal to the limb's constraint forces (the
  representative the reference mechanism (docs) fixes: for a P-R-S limb the force along the rod).

Nothing here knows a particular mechanism; the math is batched over poses.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Optional, Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pm_dhj.core.errors import ModelError
from pm_dhj.core.readonly import freeze_fields
from pm_dhj.core.spatial import skew
from pm_dhj.kinematics.cache import once_per_model
from pm_dhj.kinematics.closure import constraint_residual, rank
from pm_dhj.mechanism.record import Mechanism

if TYPE_CHECKING:  # annotations only
    from pm_dhj.kinematics.limbs import Limb


NULL_RCOND = 1e-9
FORCE_TOL = 1e-6


@dataclass(frozen=True)
class TwistSystem:
    """A limb's twist system at a batch of N poses (world axes, at the platform centre):
    ``twists`` (N, 6, n) span it; ``passive`` (N, 6, n') span it with the actuator locked;
    ``actuated`` (N, 6) is the twist of a unit actuator velocity; ``changed`` (N,) marks poses
    where its internal loops lost or gained a freedom against the home count."""

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    twists: np.ndarray
    passive: np.ndarray
    actuated: np.ndarray
    changed: np.ndarray
    plain: bool = True
    """The twists are the passive ones and the actuated one (a limb without internal loops)."""


def scale_matrix(length: NDArray[np.float64]) -> NDArray[np.float64]:
    """``D = diag(1/L, 1/L, 1/L, 1, 1, 1)`` per pose: makes twists (and wrenches via D^-1)
    unit-free."""
    d = np.ones(length.shape + (6,))
    d[..., :3] = 1.0 / length[..., None]
    return d


def limb_twists(
    joint_jacobian: NDArray[np.float64],
    centre: NDArray[np.float64],
    closure_points: NDArray[np.float64],
    limbs: list[Limb],
    internal: Optional[InternalLoops] = None,
) -> list[TwistSystem]:
    """Every limb's :class:`TwistSystem`: its joints' unit twists (world axes, at the platform
    centre) plus its closure's (a spherical loop adds the three rotations about its centre).

    Parameters
    ----------
    joint_jacobian : array (N, 6, nv)
        Pinocchio's ``data.J`` (WORLD: twists at the world origin).
    centre : array (N, 3)
        Platform centre.
    closure_points : array (N, n_limbs, 3)
        Centre of each limb's spherical closure (ignored for rigid ones).
    internal : :class:`InternalLoops`, optional
        Loop-constraint Jacobians of the limbs' internal loops, where some limb has one.
    """
    shifted = joint_jacobian.copy()
    shifted[:, :3] -= skew(centre) @ joint_jacobian[:, 3:]
    out = []
    for k, limb in enumerate(limbs):
        columns = shifted[:, :, list(limb.idx_v)] * limb.path_mask
        closure = np.zeros(columns.shape[:2] + (0,))
        if limb.n_closure_twists:
            offset = closure_points[:, k] - centre
            eye = np.broadcast_to(np.eye(3), offset.shape[:-1] + (3, 3))
            closure = np.concatenate([skew(offset), eye], axis=-2)
        if limb.internal_rows:
            assert internal is not None  # a limb with internal loops comes with them
            out.append(internal.system(k, limb, columns, closure))
            continue
        a = limb.actuated_column
        out.append(
            TwistSystem(
                np.concatenate([columns, closure], axis=-1),
                np.concatenate([np.delete(columns, a, axis=-1), closure], axis=-1),
                columns[..., a],
                np.zeros(len(columns), dtype=bool),
            )
        )
    return out


@dataclass(frozen=True)
class InternalLoops:
    """The internal loops of the limbs at N poses: ``jacobian`` (N, rows, nv) their stacked
    constraint Jacobian (rows: :attr:`Limb.internal_rows` of every limb, in order), the unit-free
    row and column weights, and each limb's joint freedoms under them at home (``freedoms``).

    A limb's joint velocities ``q_dot`` keep its internal loops closed where ``K q_dot = 0``:
    in the unit-free coordinates ``z = W q_dot`` they are the null space ``N`` of
    ``W_r K W^-1`` (SVD, the home's dimension); its twists are ``J W^-1 N``, its passive ones
    ``J W^-1 N Q`` with ``Q`` the null space of the actuator's row of ``N``, its actuated twist
    ``J W^-1 z*`` with ``z* = N c^T w_a / |c|^2`` the least-norm unit actuator velocity.
    """

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    jacobian: np.ndarray
    row_weights: np.ndarray
    column_weights: np.ndarray
    freedoms: tuple
    starts: tuple = ()
    """Per limb, its first row in :attr:`jacobian`."""

    @staticmethod
    def rows(limbs: Sequence[Limb]) -> list[int]:
        """The rows of the stacked loop residual that :attr:`jacobian` keeps (limb order)."""
        return [r for limb in limbs for r in limb.internal_rows]

    def system(
        self, k: int, limb: Limb, columns: NDArray[np.float64], closure: NDArray[np.float64]
    ) -> TwistSystem:
        rows = slice(self.starts[k], self.starts[k] + len(limb.internal_rows))
        cols = list(limb.idx_v)
        w = self.column_weights[cols]
        kz = self.jacobian[:, rows][:, :, cols] * self.row_weights[rows, None] / w
        m = self.freedoms[k]
        _, sv, vh = np.linalg.svd(kz, full_matrices=True)
        basis = np.swapaxes(vh[:, len(cols) - m :, :], -1, -2)  # (N, n, m)
        rank = np.sum(sv > NULL_RCOND * np.maximum(sv[:, :1], 1e-300), axis=-1)
        per_z = columns / w
        c = basis[:, limb.actuated_column, :]
        with np.errstate(invalid="ignore", divide="ignore"):
            z_act = basis @ (c / np.sum(c**2, axis=-1, keepdims=True))[..., None]
        locked = np.swapaxes(np.linalg.svd(c[:, None, :], full_matrices=True)[2][:, 1:, :], -1, -2)
        return TwistSystem(
            np.concatenate([per_z @ basis, closure], axis=-1),
            np.concatenate([per_z @ basis @ locked, closure], axis=-1),
            (per_z @ z_act)[..., 0] * w[limb.actuated_column],
            rank != len(cols) - m,
            plain=False,
        )


def null_space(matrix_t: NDArray[np.float64], count: int) -> NDArray[np.float64]:
    """An orthonormal basis (..., 6, count) of the vectors orthogonal to the rows of
    ``matrix_t`` (..., n, 6).

    Where ``n = 6 - count`` (a limb's twists, as many as its freedoms) it is the last ``count``
    columns of the complete ``Q`` of a vectorised Householder QR of ``matrix_t^T`` (all poses
    at once, no LAPACK call per pose); otherwise the last right singular vectors (SVD). Callers
    use only the span (their results do not depend on the basis within it).
    """
    n = matrix_t.shape[-2]
    if n != 6 - count or n == 0:
        _, _, vh = np.linalg.svd(matrix_t, full_matrices=True)
        return np.swapaxes(vh[..., 6 - count :, :], -1, -2)
    return householder_complement(np.swapaxes(matrix_t, -1, -2))


def householder_complement(
    a: NDArray[np.float64],
    first: Optional[int] = None,
    diagonal: Optional[list[NDArray[np.float64]]] = None,
) -> NDArray[np.float64]:
    """Columns ``first..5`` of ``Q`` in ``a = Q R`` (Householder), for ``a`` of shape
    (..., 6, n); ``first`` defaults to ``n`` (the complement of the span of ``a``). A list
    given as ``diagonal`` receives ``|R_kk|`` (..., ) for each column ``k``."""
    a = np.array(a, dtype=float)
    n = a.shape[-1]
    first = n if first is None else first
    reflectors = []
    for k in range(n):
        v = a[..., k:, k].copy()
        norm = np.linalg.norm(v, axis=-1)
        if diagonal is not None:
            diagonal.append(norm)
        v[..., 0] += np.where(v[..., 0] >= 0, norm, -norm)
        length = np.linalg.norm(v, axis=-1, keepdims=True)
        v = np.divide(v, length, out=np.zeros_like(v), where=length > 0)
        if k + 1 < n:  # the last column's R entry is not needed
            a[..., k:, k + 1 :] -= (
                2
                * v[..., :, None]
                * np.einsum("...i,...ij->...j", v, a[..., k:, k + 1 :])[..., None, :]
            )
        reflectors.append(v)
    q = np.zeros(a.shape[:-2] + (6, 6 - first))
    q[..., first:, :] = np.eye(6 - first)
    for k in reversed(range(n)):
        v = reflectors[k]
        q[..., k:, :] -= (
            2 * v[..., :, None] * np.einsum("...i,...ij->...j", v, q[..., k:, :])[..., None, :]
        )
    return q


def canonical_constraints(
    basis_scaled: NDArray[np.float64], d: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Constraint wrench basis -> unit forces (or unit couples), largest force component > 0.

    ``basis_scaled``: (N, 6, c) orthonormal in scaled wrench coordinates ``[L f; m]``.
    Returns (N, 6, c) wrenches ``[f; m]`` and a bool (N, c) telling which are forces.
    """
    wrench = basis_scaled * d[..., :, None]
    forces_scaled = basis_scaled[..., :3, :]
    c = basis_scaled.shape[-1]
    if c == 1:  # the SVD of a 3x1 force part: its norm, and a unit right factor
        sv = np.linalg.norm(forces_scaled, axis=-2)
        vt = np.ones(sv.shape + (1,))
    else:
        _, sv, vt = np.linalg.svd(forces_scaled, full_matrices=True)
    sv_full = np.zeros(sv.shape[:-1] + (c,))
    sv_full[..., : sv.shape[-1]] = sv
    mixed = wrench @ np.swapaxes(vt, -1, -2)
    is_force = sv_full > FORCE_TOL
    norm = np.where(
        is_force,
        np.linalg.norm(mixed[..., :3, :], axis=-2),
        np.linalg.norm(mixed[..., 3:, :], axis=-2),
    )
    mixed = mixed / norm[..., None, :]
    key = np.where(is_force[..., None, :], mixed[..., :3, :], mixed[..., 3:, :])
    biggest = np.take_along_axis(key, np.argmax(np.abs(key), axis=-2)[..., None, :], axis=-2)
    return mixed * np.sign(biggest), is_force


def actuation_wrench(
    passive_null_scaled: NDArray[np.float64],
    act_twist_scaled: NDArray[np.float64],
    constraints: NDArray[np.float64],
    is_force: NDArray[np.bool_],
    d: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Unit-reciprocal actuation wrench, orthogonal to the limb's constraint forces/couples."""
    recip = np.einsum("nij,ni->nj", passive_null_scaled, act_twist_scaled)
    with np.errstate(invalid="ignore", divide="ignore"):  # a limb at a serial singularity
        coef = recip / np.sum(recip**2, axis=-1, keepdims=True)
    wrench = np.einsum("nij,nj->ni", passive_null_scaled, coef) * d
    if constraints.shape[-1] == 0:
        return wrench
    # Condition k compares force parts if constraint k is a force, moment parts if a couple:
    # key_k(W_a - sum_j alpha_j W_j) . key_k(W_k) = 0 for every k.
    forces, moments = constraints[..., :3, :], constraints[..., 3:, :]
    gram = np.where(
        is_force[..., :, None],
        np.einsum("nik,nij->nkj", forces, forces),
        np.einsum("nik,nij->nkj", moments, moments),
    )
    rhs = np.where(
        is_force,
        np.einsum("nik,ni->nk", forces, wrench[..., :3]),
        np.einsum("nik,ni->nk", moments, wrench[..., 3:]),
    )
    # pinv, not solve: one degenerate pose (a limb at a serial singularity) must not fail the batch
    alpha = np.einsum("nkj,nj->nk", _pinv(gram), rhs)
    return wrench - np.einsum("nij,nj->ni", constraints, alpha)


def _complements(scaled, passive, actuated, c):
    """Orthonormal bases of the scaled wrenches reciprocal to a limb's twists (N, 6, c) and to
    its passive twists (N, 6, c + 1).

    Where the limb has exactly ``6 - c`` twists and one passive twist fewer (the twists span
    the passive ones plus the actuated one), one Householder QR of ``[passive, actuated]``
    gives both: its ``Q``'s columns from ``6 - c - 1`` on are orthogonal to the passive twists,
    from ``6 - c`` on to all of them; and ``prod |R_kk|``, the volume the twists span (else
    ``None``)."""
    k = scaled.shape[-1]
    if k == 6 - c and passive.shape[-1] == k - 1 and k >= 1:
        diagonal: list = []
        both = householder_complement(
            np.concatenate([passive, actuated[..., None]], axis=-1), k - 1, diagonal
        )
        return both[..., 1:], both, np.prod(diagonal, axis=0)
    null = null_space(np.swapaxes(scaled, -1, -2), c) if c else scaled[..., :0]
    return null, null_space(np.swapaxes(passive, -1, -2), c + 1), None


def _pinv(gram):
    """Pseudo-inverses of symmetric Gram matrices (N, c, c); ``1/g`` (0 where ``g`` is 0, as
    ``pinv``'s cutoff) when ``c`` is 1, without an SVD per pose."""
    if gram.shape[-1] != 1:
        return np.linalg.pinv(gram)
    cutoff = 1e-15 * np.abs(gram)  # pinv's default rcond on a 1x1 matrix: only 0 is dropped
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(np.abs(gram) > cutoff, 1.0 / gram, 0.0)


def inverse_jacobian_from_twists(
    systems: list[TwistSystem],
    n_constraints: list[int],
    length: NDArray[np.float64],
    reference: Optional[NDArray[np.float64]] = None,
    with_inverse: bool = False,
) -> tuple[np.ndarray, ...]:
    """``G^T`` (N, n_a + c, 6) from each limb's :class:`TwistSystem`: the generic seed eq.
    irk; and where the constraint wrench system changed rank (N,): a limb's twists losing or
    gaining a dimension against its count at home, or (over-constrained) the span of all
    constraint wrenches no longer having the rank of ``reference`` (a constraint singularity,
    where ``G_c`` is undefined). A limb whose actuated twist falls in the span of its passive
    ones, or (over-constrained) a span of more than ``r`` constraint wrenches, is an inverse
    (type I) singularity instead, where the platform with its actuators free loses a freedom:
    not flagged; with ``with_inverse`` those poses (N,) are returned third.

    ``reference`` (6, r), for an over-constrained mechanism (the limbs' constraint wrenches
    outnumber ``r = 6 - f``): their span is reduced to ``r`` rows by
    :func:`constraint_basis`, each of unit norm in ``[L f; m]`` (forces, couples or mixed
    wrenches; ``J_a`` does not depend on the choice, ``cond(G)`` does).
    """
    d = scale_matrix(length)
    actuation, constraint_rows = [], []
    changed = np.zeros(length.shape, dtype=bool)
    inverse = np.zeros(length.shape, dtype=bool)
    for system, c in zip(systems, n_constraints):
        scaled = system.twists * d[..., :, None]
        passive, actuated = system.passive * d[..., :, None], system.actuated * d
        null, p_null, volume = _complements(scaled, passive, actuated, c)
        volume = volume if system.plain else None  # else [passive, actuated] is not a T
        limb = _rank_changed(scaled, null, 6 - c, volume)
        if limb.any():  # the actuated twist in the span of the passive ones: type I, not G_c
            lost = _inverse_type(scaled[limb], passive[limb], 6 - c)
            inverse[np.flatnonzero(limb)[lost]] = True
            limb[np.flatnonzero(limb)[lost]] = False
        changed |= limb | system.changed
        cons, is_force = limb_constraints(null, d)
        actuation.append(actuation_wrench(p_null, actuated, cons, is_force, d))
        constraint_rows.append(cons)
    constraints = np.concatenate(constraint_rows, axis=-1)
    if reference is not None:
        rank = _rank(constraints / d[..., :, None])
        # fewer: the platform gains a freedom (a constraint singularity); more: with its
        # actuators free it loses one, a limb (nearly) gains a constraint: type I
        changed |= rank < reference.shape[-1]
        inverse |= rank > reference.shape[-1]
        # the basis itself, unscaled to [f; m]: forces, couples or mixed, but smooth
        constraints = constraint_basis(constraints, d, reference) * d[..., :, None]
    rows = np.concatenate([np.stack(actuation, axis=-1), constraints], axis=-1)
    if with_inverse:
        return np.swapaxes(rows, -1, -2), changed, inverse & ~changed
    return np.swapaxes(rows, -1, -2), changed


def _inverse_type(scaled, passive, expected):
    """Where a limb's twists (n, 6, k) lost rank against ``expected`` because its actuated twist
    lies in the span of its passive ones (n, 6, k'), which keep rank ``expected - 1``: an
    inverse (type I) singularity of that limb, where it gains a constraint (the actuator's
    motion leaves the platform still), not a constraint singularity."""
    full, locked = _rank(scaled), _rank(passive)
    return (full < expected) & (full == locked) & (locked == expected - 1)


def _rank(matrices):
    """Numerical rank (...,) of matrices (..., 6, k), relative tolerance :data:`NULL_RCOND`."""
    if not matrices.shape[-1]:
        return np.zeros(matrices.shape[:-2], dtype=int)
    sv = np.linalg.svd(matrices, compute_uv=False)
    return np.sum(sv > NULL_RCOND * sv[..., :1], axis=-1)


def _rank_changed(scaled, null, expected, volume=None):
    """Where the scaled twists (N, 6, k) do not have rank ``expected``; ``null`` (N, 6, 6 - k')
    is the orthonormal basis of the wrenches reciprocal to them.

    Where ``k == expected``, the volume they span, ``|det [T, null]|`` (or ``volume`` if the
    caller has it from a QR), is the product of the singular values of ``T`` (the basis is
    orthonormal and orthogonal to it), so ``sv_min / sv_max >= volume / |T|_F^k``: that settles
    the full rank of all but the near-deficient poses, which take the SVD of :func:`_rank`."""
    k = scaled.shape[-1]
    if k != expected or null.shape[-1] != 6 - k:
        return _rank(scaled) != expected
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        if volume is None:
            volume = np.linalg.det(np.concatenate([scaled, null], axis=-1))
        bound = np.abs(volume) / np.linalg.norm(scaled, axis=(-2, -1)) ** k
    undecided = ~(bound >= NULL_RCOND)
    changed = np.zeros(scaled.shape[:-2], dtype=bool)
    if undecided.any():
        changed[undecided] = _rank(scaled[undecided]) != expected
    return changed


def limb_constraints(
    null: NDArray[np.float64], d: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """A limb's constraint wrenches (N, 6, c) from the orthonormal basis ``null`` of the scaled
    wrenches reciprocal to its twists: unit forces or couples, and which are forces (N, c)."""
    if not null.shape[-1]:
        shape = null.shape[:-2]
        return np.zeros(shape + (6, 0)), np.zeros(shape + (0,), bool)
    return canonical_constraints(null, d)


def constraint_basis(
    constraints: NDArray[np.float64], d: NDArray[np.float64], reference: NDArray[np.float64]
) -> NDArray[np.float64]:
    """An orthonormal basis (N, 6, r), in scaled coordinates ``[L f; m]``, of the span of an
    over-constrained mechanism's constraint wrenches (N, 6, K), ``K > r``.

    The span is the mechanism's constraint wrench system (rank-revealing SVD); within it the
    basis nearest the ``reference`` basis of the home configuration is taken (orthogonal
    Procrustes: ``U_r Q`` with ``Q`` the polar factor of ``U_r^T R``), so that it is
    deterministic and changes smoothly along a sweep: no sign flips or swaps between
    neighbouring poses, whatever order the SVD returns.
    """
    r = reference.shape[-1]
    u = np.linalg.svd(constraints / d[..., :, None], full_matrices=False)[0][..., :r]
    w, _, vt = np.linalg.svd(np.swapaxes(u, -1, -2) @ reference)
    return u @ (w @ vt)


def nominal_constraint_counts(clm: Mechanism) -> tuple[list[int], Optional[NDArray[np.float64]]]:
    """Constraint wrenches per limb at the home configuration, and the reference basis of their
    span where they outnumber ``6 - f`` (over-constraint; else ``None``).

    The span must have rank ``6 - f`` (numerical rank, unit-free), else a ModelError.
    """
    reference = screw_reference(clm)
    return reference.counts, reference.basis


@dataclass(frozen=True)
class ScrewReference:
    """What the screw layer takes from the home configuration: constraint wrenches per limb
    (``counts``), the reference basis of an over-constrained span (``basis``, else None) and
    each limb's joint freedoms under its internal loops (``freedoms``)."""

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    counts: list
    basis: Optional[np.ndarray]
    freedoms: tuple


def screw_reference(clm: Mechanism) -> ScrewReference:
    """The :class:`ScrewReference` of ``clm`` (computed once per model)."""
    return once_per_model(clm, "screw_reference", _screw_reference)


def _screw_reference(clm):
    data, cdatas = clm.new_data()
    jw, centre, closures, _ = _pose_kinematics(clm, data, clm.q_home)
    loops = constraint_residual(clm, data, cdatas, clm.q_home)[1]
    freedoms = tuple(_internal_freedoms(clm, limb, loops) for limb in clm.limbs)
    internal = internal_loops(clm, loops[None], freedoms)
    systems = limb_twists(jw, centre, closures, clm.limbs, internal)
    d = scale_matrix(np.array([characteristic_length(clm)]))
    counts, wrenches = [], []
    for system in systems:
        scaled = system.twists * d[:, :, None]
        counts.append(6 - int(_rank(scaled)[0]))
        null = null_space(np.swapaxes(scaled, -1, -2), counts[-1])
        wrenches.append(limb_constraints(null, d)[0])
    need = 6 - clm.motion.dof
    if sum(counts) == need:
        return ScrewReference(counts, None, freedoms)
    stacked = np.concatenate(wrenches, axis=-1)[0] / d[0][:, None]
    u, sv, _ = np.linalg.svd(stacked, full_matrices=False)
    rank = int(np.sum(sv > NULL_RCOND * max(sv[0], 1e-300))) if sv.size else 0
    if rank != need:
        raise ModelError(
            f"{clm.path}: the limbs' constraint wrenches {counts} span {rank} dimensions but the "
            f"motion {clm.motion.name} needs {need}"
        )
    return ScrewReference(counts, canonical_basis(u[:, :need]), freedoms)


def canonical_basis(u: NDArray[np.float64]) -> NDArray[np.float64]:
    """The orthonormal basis of span ``u`` (6, r) nearest the coordinate axes it is most aligned
    with (orthogonal Procrustes onto those axes): ``f_z, m_x, m_y`` exactly for a planar
    mechanism, whatever order the SVD returned; deterministic in every length unit."""
    r = u.shape[1]
    axes = np.sort(np.argsort(-np.round(np.sum(u**2, axis=1), 12), kind="stable")[:r])
    w, _, vt = np.linalg.svd(u.T @ np.eye(6)[:, axes])
    return u @ (w @ vt)


def internal_loops(
    clm: Mechanism, jacobian: NDArray[np.float64], freedoms: tuple[int, ...]
) -> Optional[InternalLoops]:
    """The :class:`InternalLoops` of ``clm`` from the stacked loop Jacobian (N, rows, nv), or
    None where no limb has an internal loop."""
    limbs = clm.limbs or ()
    rows = InternalLoops.rows(limbs)
    if not rows:
        return None
    starts = np.cumsum([0, *(len(lb.internal_rows) for lb in limbs)])[:-1]
    return InternalLoops(
        jacobian[:, rows],
        clm.constraint_weights[rows],
        clm.step_weights,
        freedoms,
        tuple(int(k) for k in starts),
    )


def _internal_freedoms(clm, limb, jac):
    """Joint freedoms of a limb under its internal loops at home (0 where it has none), from
    the stacked loop Jacobian ``jac`` there."""
    if not limb.internal_rows:
        return 0
    cols = list(limb.idx_v)
    rows = list(limb.internal_rows)
    kz = jac[rows][:, cols] * clm.constraint_weights[rows, None] / clm.step_weights[cols]
    return len(cols) - rank(kz, NULL_RCOND)


def characteristic_length(clm: Mechanism) -> float:
    """The largest offset of a platform point, or the model size where the points coincide
    with the platform origin (a single point there)."""
    length = float(np.max(np.linalg.norm(clm.point_offsets, axis=-1), initial=0.0))
    return length if length > 1e-9 * clm.size else clm.size


def _closure_point(clm, data, limb):
    if not limb.n_closure_twists:
        return np.zeros(3)
    cm = clm.constraint_models[limb.loop_index]
    joint, placement = (
        (cm.joint1_id, cm.joint1_placement)
        if limb.platform_side == 0
        else (cm.joint2_id, cm.joint2_placement)
    )
    return data.oMi[joint].act(placement.translation)


def _pose_kinematics(clm, data, q):
    """(data.J, centre, closure points, platform points) at a closed configuration, batch of 1."""
    pin.computeJointJacobians(clm.model, data, q)
    pin.updateFramePlacements(clm.model, data)
    centre = data.oMf[clm.platform_frame].translation.copy()
    closures = np.array([_closure_point(clm, data, limb) for limb in clm.limbs])
    points = np.array(
        [data.oMf[f].act(off) - centre for f, off in zip(clm.point_frames, clm.point_offsets)]
    )
    return data.J[None].copy(), centre[None], closures[None], points
