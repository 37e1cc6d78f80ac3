"""d_far, the start of the heating branch, has one home: confgas.theory.D_FAR."""

import inspect

import pytest

from confgas import theory
from confgas.analysis import load_scene
from confgas.theory import sonine


def test_every_default_is_the_constant():
    assert theory.D_FAR == 2.0       # the seed's convention (docs/theory.md#normal-solutions)
    table = inspect.signature(theory.TransportTable).parameters
    assert table["d_far"].default is theory.D_FAR
    assert table["delta_range"].default == (0.0, theory.D_FAR)
    assert inspect.signature(sonine.normal_solution).parameters["d_far"].default is theory.D_FAR


def test_scene_range_of_delta_star0_is_d_far():
    scene = load_scene("fig4")
    scene["initial"]["delta_star0"] = theory.D_FAR * 1.01
    with pytest.raises(ValueError, match=rf"initial.delta_star0.*{theory.D_FAR:g}"):
        load_scene(scene)
