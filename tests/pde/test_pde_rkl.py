"""RKL2 super-time-stepping (:mod:`confgas.pde.rkl`)."""

import math

import numpy as np
import pytest

from confgas.pde import rkl


def amplification(s, z):
    """R(z): one s-stage RKL2 step of y' = lambda y, y(0) = 1, z = lambda tau."""
    out = np.empty(1)
    rkl.step(lambda y, t, dy: (dy.__setitem__(..., z * y), 0)[1], np.ones(1), 0.0, 1.0, s, out)
    return out[0]


@pytest.mark.parametrize("s", [2, 3, 6, 12])
def test_rkl2_is_stable_to_its_bound_and_second_order(s):
    """Meyer–Balsara–Aslam: |R(z)| <= 1 on z in [-(s^2 + s - 2)/2, 0] (sampled at 2001 points,
    1e-12 for round-off) and not 20 % beyond (the measured edge lies 0-16 % beyond it);
    local error |R(-h) - e^-h| ~ h^3 (second order): measured ratio 7.9-8.0 per halving,
    accepted 7-9; the stage times end at 1 (consistency)."""
    edge = -(s * s + s - 2) / 2
    assert max(abs(amplification(s, z)) for z in np.linspace(edge, 0, 2001)) <= 1 + 1e-12
    assert max(abs(amplification(s, z)) for z in np.linspace(1.2 * edge, edge, 400)) > 1
    ratio = abs(amplification(s, -0.02) - math.exp(-0.02)) / abs(amplification(s, -0.01) - math.exp(-0.01))
    assert 7 < ratio < 9, ratio
    assert abs(rkl.coefficients(s)[4][s] - 1) < 1e-12


def test_rkl2_stage_count_and_bad_input():
    """The fewest stages s >= 2 with tau <= tau_fe (s^2 + s - 2)/4 (s = 2, 3, 4, 5 cover 1, 2.5,
    4.5, 7 tau_fe); nonpositive tau_fe and s < 2 are refused."""
    assert rkl.stages(1.0, 1.0) == 2
    assert rkl.stages(4.5, 1.0) == 4 and rkl.stages(5.0, 1.0) == 5
    for tau in (0.3, 2.0, 17.0, 400.0):
        s = rkl.stages(tau, 1.0)
        assert tau <= (s * s + s - 2) / 4 and (s == 2 or tau > ((s - 1) ** 2 + s - 3) / 4)
    with pytest.raises(ValueError, match="tau_fe"):
        rkl.stages(1.0, 0.0)
    with pytest.raises(ValueError, match="s = 1"):
        rkl.coefficients(1)
