"""Parameter validation: clear ValueErrors naming the parameter, never an overflow or a NaN."""

import math

import pytest

from confgas.params import check_alpha, check_int, check_positive, check_range


@pytest.mark.parametrize("value", [math.inf, math.nan, 2.5, True])
def test_check_int_refuses(value):
    with pytest.raises(ValueError, match="seeds"):
        check_int("seeds", value, 1)


def test_messages_name_parameter_and_range():
    with pytest.raises(ValueError, match=r"alpha = 1.5 is outside the allowed range \(0, 1\]"):
        check_alpha(1.5)
    with pytest.raises(ValueError, match=r"k = -1.0 is outside the allowed range \(0, inf\)"):
        check_positive("k", -1)
    with pytest.raises(ValueError, match="not finite"):
        check_range("x", math.nan, 0, 1)
    assert check_int("n", 3.0, 1) == 3


def test_complex_amplitude():
    from confgas.params import complex_amplitude

    assert complex_amplitude("a", [1.0, -2.0]) == 1 - 2j
    assert complex_amplitude("a", 0.5) == 0.5
    with pytest.raises(ValueError, match="give a number or"):
        complex_amplitude("initial.rho", [1, 2, 3])
    with pytest.raises(ValueError, match="initial.rho"):
        complex_amplitude("initial.rho", [math.inf, 0])
