import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from pm_dhj import InputError, MotionType
from pm_dhj.core.conventions import (
    euler_rate_inverse,
    euler_rate_matrix,
    euler_xyz_to_matrix,
    matrix_to_euler_xyz,
    scale_poses,
)
from pm_dhj.core.units import parse_units

angle = st.floats(-3.0, 3.0)
half = st.floats(-1.5, 1.5)


def _axis(k, a):
    """Elementary rotation about axis k, written out by hand (independent of the library)."""
    c, s = np.cos(a), np.sin(a)
    return [
        np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
        np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
        np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
    ][k]


@given(angle, half, angle)
@settings(max_examples=60)
def test_euler_matrix_is_rx_ry_rz_and_inverts_single_and_batched(rx, ry, rz):
    rot = euler_xyz_to_matrix(rx, ry, rz)
    assert np.allclose(rot, _axis(0, rx) @ _axis(1, ry) @ _axis(2, rz), atol=1e-12)
    assert np.allclose(matrix_to_euler_xyz(rot), [rx, ry, rz], atol=1e-9)
    batch = matrix_to_euler_xyz(np.stack([rot, rot.T @ rot]))
    assert batch.shape == (2, 3) and np.allclose(batch[0], [rx, ry, rz], atol=1e-9)


@pytest.mark.parametrize(
    "angles",
    [(0.3, np.pi / 2, 0.2), (-0.7, -np.pi / 2, 0.4), (2.9, np.pi / 2, 0.8), (0.3, 0.4, -0.5)]
    + [(0.2, np.pi / 2 - d, -0.1) for d in (1e-13, 1e-9, 1e-6)],
)
def test_one_matrix_and_a_batch_give_the_same_angles_that_map_back(angles):
    rot = euler_xyz_to_matrix(*angles)
    single = matrix_to_euler_xyz(rot)
    batch = matrix_to_euler_xyz(np.stack([np.eye(3), rot, rot]))
    assert np.array_equal(single, batch[1]) and np.array_equal(batch[1], batch[2])
    assert np.abs(euler_xyz_to_matrix(*single) - rot).max() < 1e-12
    assert abs(single[1]) <= np.pi / 2


def test_at_gimbal_lock_rz_is_zero_and_rx_carries_the_turn_as_in_scipy():
    rot = euler_xyz_to_matrix(0.3, np.pi / 2, 0.2)
    rx, ry, rz = matrix_to_euler_xyz(rot)
    assert rz == 0.0 and rx == pytest.approx(0.5, rel=1e-12) and ry == pytest.approx(np.pi / 2)
    rx, _, rz = matrix_to_euler_xyz(euler_xyz_to_matrix(-0.7, -np.pi / 2, 0.4))
    assert rz == 0.0 and rx == pytest.approx(-1.1, rel=1e-12)
    with pytest.warns(UserWarning, match="Gimbal lock"):
        scipy_angles = Rotation.from_matrix(rot).as_euler("XYZ")
    assert np.allclose(scipy_angles, matrix_to_euler_xyz(rot), atol=1e-12)


def test_euler_matrix_equals_scipys_xyz_on_a_batch():
    angles = np.random.default_rng(4).uniform(-4, 4, (500, 3))
    ours = euler_xyz_to_matrix(angles[:, 0], angles[:, 1], angles[:, 2])
    assert np.abs(ours - Rotation.from_euler("XYZ", angles).as_matrix()).max() < 1e-14
    assert euler_xyz_to_matrix(0.1, 0.2, 0.3).shape == (3, 3)


@given(angle, st.floats(-1.4, 1.4))
def test_euler_rate_inverse_inverts_the_rate_matrix(rx, ry):
    assert np.allclose(euler_rate_inverse(rx, ry) @ euler_rate_matrix(rx, ry), np.eye(3), atol=1e-9)


def test_scale_poses_scales_lengths_only():
    assert scale_poses([[1.0, 2, 3, 0.1, 0.2, 0.3]], 1000).tolist() == [
        [1000, 2000, 3000, 0.1, 0.2, 0.3]
    ]


def test_motion_type_rejects_malformed_text():
    with pytest.raises(InputError, match="TyTzRxRy"):
        MotionType.parse("TyQz")
    with pytest.raises(InputError, match="twice"):
        MotionType.parse("TxTx")


@pytest.mark.parametrize("bad", ["", "km", "m,m", ["m", "inch"], 3])
def test_parse_units_rejects_bad_units(bad):
    with pytest.raises(InputError, match="units"):
        parse_units(bad)
