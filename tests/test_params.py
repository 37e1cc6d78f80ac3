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


def test_hydrodynamic_box_refuses_a_box_of_a_few_free_paths_and_warns_near_one():
    from confgas.params import HydrodynamicsWarning, check_hydrodynamic_box

    # N = 3 at n = 0.05 (the compare_imposed case): box 0.39 l, k_min l = 16
    with pytest.raises(ValueError, match=r"imposed: N = 3 .* fewer than two mean free paths.*N >= 80"):
        check_hydrodynamic_box("imposed", 3, 0.05)
    with pytest.warns(HydrodynamicsWarning, match="k_min l = 1.62"):
        check_hydrodynamic_box("x", 300, 0.05)
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert check_hydrodynamic_box("x", 2000, 0.05) == pytest.approx(2 * math.pi / 10)   # the seed's box


def test_imposed_scene_with_three_disks_is_refused_at_load():
    from confgas.analysis import load_scene
    from confgas.analysis.schema import SceneError

    with pytest.raises((SceneError, ValueError), match="fewer than two mean free paths"):
        load_scene("compare_imposed", ["imposed.N=3"])
