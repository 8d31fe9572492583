import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from pm_dhj.spatial import point_velocity_matrix, point_velocity_rows, skew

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
