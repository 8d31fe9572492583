"""The rotations module against SciPy's Rotation, the reference (random rotations, batches)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from pm_dhj.core import rotations

RNG = np.random.default_rng(2026)
ROT = Rotation.random(200, random_state=7)


def test_euler_angles_are_scipy_xyz_both_ways():
    angles = ROT.as_euler("XYZ")
    np.testing.assert_allclose(
        rotations.euler_xyz_to_matrix(*angles.T), ROT.as_matrix(), atol=1e-14
    )
    np.testing.assert_allclose(rotations.matrix_to_euler_xyz(ROT.as_matrix()), angles, atol=1e-12)


def test_gimbal_lock_angles_map_back_to_the_matrix():
    for ry in (np.pi / 2, -np.pi / 2):
        rot = Rotation.from_euler("XYZ", [0.3, ry, 0.2]).as_matrix()
        back = rotations.euler_xyz_to_matrix(*rotations.matrix_to_euler_xyz(rot))
        np.testing.assert_allclose(back, rot, atol=1e-12)


def test_euler_rates_give_scipy_angular_velocity():
    """``w = E(rx, ry) angle_rates``: against a central difference of SciPy's rotations."""
    angles, rates, h = ROT.as_euler("XYZ")[:50], RNG.normal(size=(50, 3)), 1e-6
    plus = Rotation.from_euler("XYZ", angles + h * rates)
    minus = Rotation.from_euler("XYZ", angles - h * rates)
    omega = (plus * minus.inv()).as_rotvec() / (2 * h)  # world axes
    e = rotations.euler_rate_matrix(angles[:, 0], angles[:, 1])
    np.testing.assert_allclose(np.einsum("nij,nj->ni", e, rates), omega, rtol=1e-7, atol=1e-8)
    inverse = rotations.euler_rate_inverse(angles[:, 0], angles[:, 1])
    np.testing.assert_allclose(inverse @ e, np.broadcast_to(np.eye(3), e.shape), atol=1e-9)


def test_quaternions_are_scipy_scalar_last():
    quat = ROT.as_quat()
    np.testing.assert_allclose(rotations.quaternion_matrix(quat), ROT.as_matrix(), atol=1e-14)
    np.testing.assert_allclose(rotations.quaternion_matrix(3.0 * quat), ROT.as_matrix(), atol=1e-14)
    other = Rotation.random(200, random_state=8)
    product = rotations.quaternion_product(quat, other.as_quat())
    expected = (ROT * other).as_matrix()
    np.testing.assert_allclose(rotations.quaternion_matrix(product), expected, atol=1e-13)
    conj = rotations.quaternion_matrix(rotations.quaternion_conjugate(quat))
    np.testing.assert_allclose(conj, ROT.inv().as_matrix(), atol=1e-14)


@pytest.mark.parametrize("bad", [[0.0, 0.0, 0.0, 0.0], [np.inf, 0.0, 0.0, 1.0], [np.nan, 0, 0, 1]])
def test_a_quaternion_that_is_no_rotation_gives_nan(bad):
    with np.errstate(invalid="ignore"):
        assert np.isnan(rotations.quaternion_matrix(bad)).all()


def test_logs_are_scipy_rotation_vectors():
    vec = ROT.as_rotvec()
    np.testing.assert_allclose(rotations.log3(ROT.as_matrix()), vec, atol=1e-12)
    np.testing.assert_allclose(rotations.quaternion_log(ROT.as_quat()), vec, atol=1e-12)
    for angle in (1e-9, 1e-5, np.pi - 1e-7, np.pi):  # both series and the half turn
        rot = Rotation.from_rotvec(angle * np.array([0.6, 0.0, 0.8]))
        np.testing.assert_allclose(rotations.log3(rot.as_matrix()), rot.as_rotvec(), atol=1e-7)
        got = rotations.quaternion_log(rot.as_quat())
        np.testing.assert_allclose(np.abs(got), np.abs(rot.as_rotvec()), atol=1e-12, rtol=1e-9)


def test_a_step_is_the_product_with_the_exponential():
    quat, w = ROT.as_quat(), RNG.normal(scale=0.3, size=(200, 3))
    step = rotations.quaternion_step(quat, w)
    expected = (ROT * Rotation.from_rotvec(w)).as_matrix()  # body-frame increment
    np.testing.assert_allclose(rotations.quaternion_matrix(step), expected, atol=1e-13)
