import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from pm_dhj.core.spatial import (
    line_wrench,
    moment_about,
    point_velocity,
    point_velocity_matrix,
    point_velocity_rows,
    skew,
)

vec3 = arrays(float, 3, elements=st.floats(-10, 10))


@given(vec3, vec3)
def test_skew_is_cross_product(a, b):
    assert np.allclose(skew(a) @ b, np.cross(a, b))


@given(vec3, arrays(float, 6, elements=st.floats(-10, 10)))
def test_point_velocity_rows_give_v_plus_w_cross_a(a, twist):
    expected = twist[:3] + np.cross(twist[3:], a)
    assert np.allclose(point_velocity_rows(a) @ twist, expected)


def test_point_velocity_matrix_stacks_points_batched():
    rng = np.random.default_rng(0)
    pts = rng.normal(size=(5, 4, 3))
    vp = point_velocity_matrix(pts)
    assert vp.shape == (5, 12, 6)
    assert np.allclose(vp[2, 6:9], point_velocity_rows(pts[2, 2]))


def test_a_line_wrench_does_the_power_of_its_force_at_its_point():
    """Reciprocal product ``[f; p x f] . [v; w] = f . (v + w x p)``: the three helpers agree
    with each other and with the twist/wrench conventions."""
    rng = np.random.default_rng(3)
    f, p, v, w = rng.normal(size=(4, 50, 3))
    wrench = line_wrench(f, p)
    power = np.einsum("ni,ni->n", wrench, np.concatenate([v, w], axis=-1))
    np.testing.assert_allclose(power, np.einsum("ni,ni->n", f, point_velocity(v, w, p)))
    np.testing.assert_allclose(moment_about(wrench[:, :3], wrench[:, 3:], p), 0.0, atol=1e-12)
    shifted = moment_about(wrench[:, :3], wrench[:, 3:], np.zeros(3))
    np.testing.assert_allclose(shifted, np.cross(p, f))
    np.testing.assert_allclose(
        point_velocity(v, w, p),
        (point_velocity_rows(p) @ np.concatenate([v, w], -1)[..., None])[..., 0],
    )
