"""The one finite-SI check (pm_dhj.core.validate.finite_si): finite numbers of sane magnitude,
else a typed error that names the parameter and the first bad element."""

import numpy as np
import pytest

from pm_dhj.core.errors import InputError, ModelError
from pm_dhj.core.validate import MAX_SI, finite_si


def test_good_numbers_come_back_as_a_new_float_array():
    given = np.array([1, -2, 3])
    out = finite_si(given, "xyz", shape=(3,))
    assert out.dtype == np.float64 and out.tolist() == [1.0, -2.0, 3.0]
    out[0] = 9.0
    assert given[0] == 1  # a copy: the caller's array is not the result
    assert finite_si(MAX_SI, "l").shape == ()
    assert finite_si([[0.0, -MAX_SI]], "origin").shape == (1, 2)


@pytest.mark.parametrize(
    ("values", "match"),
    [
        ([0.1, float("nan"), 0.3], r"^xyz=\[0\.1, nan, 0\.3\]: element 1 is not finite$"),
        ([0.1, 0.2, -float("inf")], r"element 2 is not finite"),
        ([0.0, 2 * MAX_SI, 0.0], r"element 1 \(2e\+06\) is beyond 1e\+06 \(SI units: m, rad\)"),
        ("0.1 0.2 0.3", r"xyz='0\.1 0\.2 0\.3': not real numbers"),
        ([1j, 0, 0], r"not real numbers"),
        ([[1, 2], [3]], r"not an array of real numbers"),
        ([0.1, 0.2], r"shape \(2,\), need \(3,\)"),
    ],
)
def test_bad_numbers_name_the_parameter_and_the_element(values, match):
    with pytest.raises(InputError, match=match) as caught:
        finite_si(values, "xyz", shape=(3,))
    assert caught.value.param == "xyz"


def test_a_matrix_names_the_row_and_column():
    matrix = np.eye(4)
    matrix[1, 3] = np.nan
    with pytest.raises(InputError, match=r"element \(1, 3\) is not finite"):
        finite_si(matrix, "placement")


def test_the_bound_follows_the_unit():
    """The same length in mm passes with scale=1000 as it does in m; beyond, the message
    gives the bound in the caller's unit and in SI."""
    assert finite_si([0.5 * MAX_SI * 1000], "xyz", scale=1000.0)[0] == 5e8
    assert finite_si([0.5 * MAX_SI], "xyz")[0] == 5e5
    with pytest.raises(InputError, match=r"beyond 1e\+09 \(1e\+06 in SI units\)"):
        finite_si([2e9], "xyz", scale=1000.0)


def test_a_file_s_numbers_raise_the_given_error_with_where_they_were_read():
    with pytest.raises(ModelError, match=r"^m\.urdf:12: xyz=\[0, 0, nan\]: element 2") as caught:
        finite_si([0, 0, float("nan")], "xyz", where="m.urdf:12", error=ModelError)
    assert not isinstance(caught.value, InputError)


def test_a_long_value_is_shortened_in_the_message():
    with pytest.raises(InputError) as caught:
        finite_si(np.r_[np.zeros(100), np.nan], "q")
    assert "element 100 is not finite" in str(caught.value) and len(str(caught.value)) < 140
