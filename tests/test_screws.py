import numpy as np
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays

from pm_dhj.screws import (force_wrench, point_velocity_matrix, point_velocity_rows, reciprocal_product,
                           rotation_twist, shift_twist, shift_wrench, skew)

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


@given(vec3, vec3, arrays(float, 6, elements=st.floats(-10, 10)), vec3)
@settings(max_examples=50)
def test_reciprocal_product_is_independent_of_reference_point(force, offset, twist, r):
    wrench = force_wrench(force, offset)
    moved = reciprocal_product(shift_wrench(wrench, r), shift_twist(twist, r))
    assert np.isclose(moved, reciprocal_product(wrench, twist), atol=1e-6 * (1 + abs(moved)))


def test_force_through_axis_is_reciprocal_to_rotation_about_it():
    point = np.array([0.3, -0.2, 0.5])
    axis = np.array([0.0, 0.6, 0.8])
    twist = rotation_twist(axis, point)
    assert abs(reciprocal_product(force_wrench(axis, point), twist)) < 1e-12
    assert abs(reciprocal_product(force_wrench([1.0, 0, 0], point + axis), twist)) < 1e-12
    assert abs(reciprocal_product(force_wrench([1.0, 0, 0], point + [0, 0, 1.0]), twist)) > 0.1
