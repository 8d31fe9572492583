"""The screw layer's batched linear algebra against plain SVDs: shared Householder complements,
the volume bound of the rank test, the closed forms for one constraint."""

import numpy as np
import pytest

from pm_dhj.kinematics.screws import (
    NULL_RCOND,
    _complements,
    _pinv,
    _rank,
    _rank_changed,
    canonical_constraints,
    householder_complement,
)


def _orthonormal_complement_of(basis, matrix):
    """``basis`` (N, 6, m) is orthonormal and orthogonal to the columns of ``matrix``."""
    gram = np.swapaxes(basis, -1, -2) @ basis
    assert np.abs(gram - np.eye(basis.shape[-1])).max() <= 1e-13
    assert np.abs(np.swapaxes(basis, -1, -2) @ matrix).max() <= 1e-13 * np.abs(matrix).max()


@pytest.mark.parametrize("c", [0, 1, 2])
def test_one_qr_gives_the_complements_of_the_twists_and_of_the_passive_twists(c):
    rng = np.random.default_rng(c)
    k = 6 - c
    twists = rng.standard_normal((50, 6, k))
    passive, actuated = twists[..., 1:], twists[..., 0]
    null, p_null, volume = _complements(twists, passive, actuated, c)
    assert null.shape == (50, 6, c) and p_null.shape == (50, 6, c + 1)
    _orthonormal_complement_of(p_null, passive)
    if c:
        _orthonormal_complement_of(null, twists)
    # the volume is the product of the singular values of the twists
    sv = np.linalg.svd(twists, compute_uv=False)
    assert np.allclose(np.abs(volume), np.prod(sv, axis=-1), rtol=1e-12)


def test_householder_complement_from_an_inner_column():
    a = np.random.default_rng(4).standard_normal((20, 6, 4))
    tail = householder_complement(a, 2)
    _orthonormal_complement_of(tail, a[..., :2])
    assert np.allclose(np.abs(np.swapaxes(tail[..., 2:], -1, -2) @ a), 0.0, atol=1e-13)


def test_the_volume_bound_decides_rank_as_the_svd_does():
    """Full-rank, nearly deficient and deficient twist sets: the bound settles the clear ones,
    the SVD the rest; the verdict is the SVD's for every one."""
    rng = np.random.default_rng(8)
    twists = rng.standard_normal((300, 6, 5))
    shrink = np.logspace(0, -14, 300)  # the smallest singular value from 1 down to 1e-14
    u, sv, vt = np.linalg.svd(twists, full_matrices=False)
    sv[:, -1] *= shrink
    twists = u @ (sv[..., None] * vt)
    null, p_null, volume = _complements(twists, twists[..., 1:], twists[..., 0], 1)
    changed = _rank_changed(twists, null, 5, volume)
    assert np.array_equal(changed, _rank(twists) != 5)
    assert changed.any() and not changed.all()
    ratio = np.linalg.svd(twists, compute_uv=False)
    assert np.array_equal(changed, ratio[:, -1] <= NULL_RCOND * ratio[:, 0])


def test_one_constraint_takes_the_closed_forms():
    rng = np.random.default_rng(2)
    basis = rng.standard_normal((30, 6, 1))
    basis /= np.linalg.norm(basis, axis=-2, keepdims=True)
    basis[0, :3] = 0.0  # a pure couple
    basis[0, 3:] /= np.linalg.norm(basis[0, 3:])
    d = np.ones((30, 6))
    wrench, is_force = canonical_constraints(basis, d)
    assert not is_force[0, 0] and is_force[1:, 0].all()
    assert np.allclose(np.linalg.norm(wrench[1:, :3, 0], axis=-1), 1.0)
    assert np.allclose(np.linalg.norm(wrench[0, 3:, 0]), 1.0)
    # the wrench is the basis vector up to scale and sign
    assert np.allclose(
        np.abs(np.einsum("ki,ki->k", wrench[..., 0], basis[..., 0])),
        np.linalg.norm(wrench[..., 0], axis=-1),
    )
    gram = np.array([[[2.0]], [[0.0]], [[1e-300]]])
    assert np.allclose(_pinv(gram)[:, 0, 0], np.linalg.pinv(gram)[:, 0, 0])
