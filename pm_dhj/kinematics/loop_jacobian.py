"""Kinematics stage, screw-free ``J_a``: from the loop-constraint Jacobian alone, any topology.

At a closed configuration the joint velocities keep every loop closed where ``K(q) q_dot = 0``
(``K``: Pinocchio's stacked constraint Jacobian). With the actuator selector ``E`` (one row
per actuated joint) and the platform's frame Jacobian ``J_p`` (twist ``[v; w]`` of the
platform centre, world axes):

    q_dot = N alpha,   q_dot_a = E N alpha,   t = J_p N alpha,
    J_a = J_p N (E N)^+                                      (= J_p [K; E]^+ [0; I])

with ``N`` a basis of the null space of ``K`` (unit-free SVD, the home configuration's
dimension). ``(E N)^+`` is the least-norm inverse: idle motions (which move no actuator and
not the platform) drop out, and with more actuators than freedoms (redundant actuation) it
is the least-squares inverse of consistent actuator rates. This needs no limb decomposition:
it cross-checks the screw layer wherever both apply and replaces it where the limbs do not
decompose (a loop joining two limbs). There the inverse Jacobian is

    G_a^T = (E N) (D J_p N)^+ D,   G_c^T = an orthonormal basis, in ``[L f; m]``, of the
    wrenches reciprocal to the permitted twists ``J_p N``

so that ``G_a^T t = q_dot_a`` on every permitted twist ``t`` and ``G_c^T t = 0``
(``D = diag(1/L, 1/L, 1/L, 1, 1, 1)``). Its actuation rows are the least-norm ones (no
constraint-wrench component), so ``cond(G)`` differs from the screw layer's choice; ``J_a``,
``J_dh`` and their indices do not.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pm_dhj.core.errors import ClosureError
from pm_dhj.core.readonly import freeze_fields
from pm_dhj.core.spatial import skew
from pm_dhj.kinematics.cache import once_per_model
from pm_dhj.kinematics.closure import close_loops, constraint_residual, rank
from pm_dhj.kinematics.screws import (
    canonical_basis,
    characteristic_length,
    constraint_basis,
    scale_matrix,
)
from pm_dhj.mechanism.record import Mechanism

RCOND = 1e-9
"""Relative singular-value threshold of every numerical rank here (unit-free matrices)."""


@dataclass(frozen=True)
class LoopFreedoms:
    """The home configuration's counts: ``freedoms`` of the joints under the loops (``nv - rank
    K``), ``platform`` (rank of the permitted platform twists), ``idle`` (joint freedoms that
    move neither the platform nor an actuator), ``actuated`` (rank of the actuators' rates)
    and ``moving`` (freedoms that move the platform or an actuator): the actuators control
    the platform where ``actuated == moving``."""

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    freedoms: int
    platform: int
    idle: int
    actuated: int = 0
    moving: int = 0
    twists: Optional[np.ndarray] = None
    """The permitted platform twists at home (6, m), unit-free (lengths / model size)."""


def platform_jacobian(
    clm: Mechanism, joint_jacobian: NDArray[np.float64], centre: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``J_p`` (N, 6, nv): twist of the platform centre (world axes) per joint velocity, from
    Pinocchio's WORLD joint Jacobians ``data.J`` (N, 6, nv) and the centre (N, 3)."""
    model = clm.model
    platform = model.frames[clm.platform_frame].parentJoint
    columns = np.zeros(model.nv, dtype=bool)
    for j in model.supports[platform][1:]:
        joint = model.joints[j]
        columns[joint.idx_v : joint.idx_v + joint.nv] = True
    jp = np.where(columns, joint_jacobian, 0.0)
    jp[:, :3] -= skew(centre) @ jp[:, 3:]
    return jp


def _null_basis(clm, loop_jacobian, freedoms):
    """``N`` (N, nv, m) in the unit-free coordinates ``z = W q_dot`` and whether the rank of
    ``W_r K W^-1`` differs from the home's (N,)."""
    kz = loop_jacobian * clm.constraint_weights[:, None] / clm.step_weights
    nv = kz.shape[-1]
    _, sv, vh = np.linalg.svd(kz, full_matrices=True)
    rcond = _rcond(clm)
    changed = np.sum(sv > rcond * np.maximum(sv[:, :1], 1e-300), axis=-1) != nv - freedoms
    return np.swapaxes(vh[:, nv - freedoms :, :], -1, -2), changed


def _rcond(clm):
    """The model's rank cutoff: :data:`RCOND`, or looser for rounded over-constrained loops."""
    return max(RCOND, clm.rank_rcond)


def _pinv(matrices):
    """Batched pseudo-inverse, relative threshold :data:`RCOND`."""
    return np.linalg.pinv(matrices, rcond=RCOND)


@dataclass(frozen=True)
class ScrewFree:
    """``J_a`` (N, 6, n_a), the permitted twists ``T = J_p N`` (N, 6, m) in ``z`` coordinates,
    the actuator map ``A = E N`` (N, n_a, m) in native actuator units, and ``changed`` (N,)
    where the loops' rank differs from the home's (a constraint singularity)."""

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    Ja: np.ndarray
    twists: np.ndarray
    actuators: np.ndarray
    changed: np.ndarray


def screw_free(
    clm: Mechanism,
    loop_jacobian: NDArray[np.float64],
    joint_jacobian: NDArray[np.float64],
    centre: NDArray[np.float64],
    freedoms: int,
) -> ScrewFree:
    """:class:`ScrewFree` at N configurations from their stacked loop Jacobians (N, rows, nv),
    world joint Jacobians (N, 6, nv) and platform centres (N, 3)."""
    basis, changed = _null_basis(clm, loop_jacobian, freedoms)
    w = clm.step_weights
    twists = (platform_jacobian(clm, joint_jacobian, centre) / w) @ basis
    actuators = basis[:, clm.actuated_idx_v, :] / w[clm.actuated_idx_v, None]
    return ScrewFree(twists @ _pinv(actuators), twists, actuators, changed)


def inverse_jacobian(
    result: ScrewFree, length: NDArray[np.float64], reference: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``G^T = [G_a^T; G_c^T]`` (N, n_a + 6 - f, 6) of the screw-free result (module doc);
    ``reference`` (6, 6 - f): the home's basis of ``G_c`` (scaled), kept by Procrustes."""
    d = scale_matrix(length)
    scaled = result.twists * d[..., :, None]
    g_a = result.actuators @ _pinv(scaled) * d[..., None, :]
    u = np.linalg.svd(scaled, full_matrices=True)[0]
    c = reference.shape[-1]
    complement = u[..., 6 - c :]  # reciprocal (orthogonal, scaled) to every permitted twist
    g_c = constraint_basis(complement * d[..., :, None], d, reference) * d[..., :, None]
    return np.concatenate([g_a, np.swapaxes(g_c, -1, -2)], axis=-2)


def home_reference(clm: Mechanism) -> NDArray[np.float64]:
    """The home configuration's basis (6, 6 - f), in ``[L f; m]`` (``L`` the characteristic
    length of the points), of the wrenches reciprocal to the permitted twists: the reference
    that keeps the screw-free ``G_c`` smooth along a sweep (cached on the model)."""
    return once_per_model(clm, "loop_reference", _home_reference)


def _home_reference(clm):
    result = screw_free_at(clm, clm.q_home[None])
    d = scale_matrix(np.array([characteristic_length(clm)]))
    u = np.linalg.svd(result.twists * d[..., :, None], full_matrices=True)[0][0]
    return canonical_basis(u[:, clm.motion.dof :])


def home_freedoms(clm: Mechanism) -> LoopFreedoms:
    """:class:`LoopFreedoms` at the home configuration (unit-free ranks), once per mechanism."""
    return once_per_model(clm, "loop_freedoms", _home_freedoms)


def _home_freedoms(clm: Mechanism) -> LoopFreedoms:
    data, cdatas = clm.new_data()
    jac = constraint_residual(clm, data, cdatas, clm.q_home)[1]
    kz = jac * clm.constraint_weights[:, None] / clm.step_weights
    rcond = _rcond(clm)
    freedoms = clm.model.nv - rank(kz, rcond)
    if clm.platform_frame is None:
        return LoopFreedoms(freedoms, 0, 0, 0, 0)
    twists, actuators = _unit_free_rates(clm, clm.q_home, freedoms)
    moving = rank(np.concatenate([twists, actuators]), rcond)
    platform = rank(twists, rcond)
    return LoopFreedoms(
        freedoms, platform, freedoms - moving, rank(actuators, rcond), moving, twists
    )


def control_ranks(clm: Mechanism, q: NDArray[np.float64]) -> tuple[int, ...]:
    """``(moving, actuated)`` at a closed configuration ``q``: the freedoms that move the platform
    or an actuator, and the rank of the actuator rates (equal where the actuators control it)."""
    twists, actuators = _unit_free_rates(clm, q, home_freedoms(clm).freedoms)
    rcond = _rcond(clm)
    return rank(np.concatenate([twists, actuators]), rcond), rank(actuators, rcond)


def _unit_free_rates(clm, q, freedoms):
    """At a closed ``q``: the permitted platform twists ``J_p N`` (6, m) and the actuator rates
    ``E N`` (n_a, m), lengths divided by the model size."""
    data, cdatas = clm.new_data()
    jac = constraint_residual(clm, data, cdatas, q)[1]
    centre = data.oMf[clm.platform_frame].translation[None]
    result = screw_free(clm, jac[None], data.J[None].copy(), centre, freedoms)
    d = np.array([1 / clm.size] * 3 + [1.0] * 3)
    lengths = clm.length_q[clm.actuated_idx_q]
    actuators = result.actuators[0] * np.where(lengths, 1 / clm.size, 1.0)[:, None]
    return result.twists[0] * d[:, None], actuators


def perturbed_configurations(
    clm: Mechanism, count: int = 3, size: float = 0.05, seed: int = 0
) -> list[NDArray[np.float64]]:
    """Closed configurations near home, each a step of ``size`` (rad, model sizes) along a random
    direction of the loops' null space, closed again (bounded Gauss-Newton); for checks that
    must not be fooled by a singular home configuration."""
    rng = np.random.default_rng(seed)
    data, cdatas = clm.new_data()
    jac = constraint_residual(clm, data, cdatas, clm.q_home)[1]
    basis, _ = _null_basis(clm, jac[None], home_freedoms(clm).freedoms)
    out = []
    for _ in range(count):
        z = basis[0] @ rng.normal(size=basis.shape[-1])
        step = size * z / max(np.abs(z).max(), 1e-300) / clm.step_weights
        try:
            out.append(close_loops(clm, pin.integrate(clm.model, clm.q_home, step)))
        except ClosureError:
            continue
    return out


def screw_free_at(clm: Mechanism, configurations: NDArray[np.float64]) -> ScrewFree:
    """:class:`ScrewFree` at closed ``configurations`` (N, nq): one Pinocchio pass each (for
    cross-checks and for ``pm-dhj jacobian --screw-free``)."""
    data, cdatas = clm.new_data()
    rows = []
    for q in np.atleast_2d(configurations):
        jac = constraint_residual(clm, data, cdatas, q)[1]
        rows.append((jac, data.J.copy(), data.oMf[clm.platform_frame].translation.copy()))
    loops, jw, centre = (np.array(a) for a in zip(*rows))
    return screw_free(clm, loops, jw, centre, home_freedoms(clm).freedoms)


__all__ = ["LoopFreedoms", "ScrewFree", "home_freedoms", "inverse_jacobian", "screw_free"]
