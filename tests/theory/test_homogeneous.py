"""Homogeneous evolution against dDelta*/ds = zeta* Delta*/2 and its exact consequences."""

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson, quad

from confgas.theory import TransportTable, homogeneous
from confgas.theory import closed_forms as cf


@pytest.mark.parametrize("alpha, d0", [(0.75, 1e-3), (0.9, 1.0), (0.6, 0.29), (1.0, 0.5)])
def test_delta_star_obeys_its_ode(alpha, d0):
    s = np.linspace(0, 30, 12001)
    h = homogeneous(alpha, d0, s)
    tab = TransportTable(alpha)
    c = tab(h.delta_star)
    # integrated form ln(D(s)/D(0)) = int zeta*/2 ds, Simpson on a 0.0025 grid: O(h^4) ~ 1e-9
    # (measured 2.3e-7 at h = 0.01 and 9.7e-10 at h = 0.0025, the fourth-order ratio)
    np.testing.assert_allclose(np.log(h.delta_star / d0)[1:], cumulative_simpson(c.zeta / 2, x=s), atol=1e-8)
    # a2 follows the normal solution (not a free relaxation)
    np.testing.assert_allclose(h.a2, c.a2, atol=1e-8)
    np.testing.assert_allclose(h.T_ratio, (d0 / h.delta_star) ** 2, rtol=1e-13)


def test_tau_and_real_time_by_quadrature():
    alpha, d0 = 0.8, 0.01
    s = np.array([0.0, 2.0, 10.0, 25.0])
    h = homogeneous(alpha, d0, s)
    fine = np.linspace(0, 25, 2501)
    hf = homogeneous(alpha, d0, fine)
    rate = lambda x: np.interp(x, fine, cf.collision_rate(hf.a2))   # noqa: E731
    tau = [quad(rate, 0, x, limit=200)[0] for x in s]
    # linear interpolation of a smooth integrand on a 0.01 grid: relative error ~1e-7
    np.testing.assert_allclose(h.tau, tau, rtol=1e-6)
    v = lambda x: np.interp(x, fine, hf.delta_star / d0)            # noqa: E731  dt/ds = v0(0)/v0(s)
    np.testing.assert_allclose(h.t, [quad(v, 0, x, limit=200)[0] for x in s], rtol=1e-6)


@pytest.mark.parametrize("alpha", [0.7, 0.9])
def test_steady_state_is_reached_and_kept(alpha):
    tab = TransportTable(alpha)
    for d0 in (1e-4, 1.5, tab.steady.delta_star):
        h = homogeneous(alpha, d0, [0.0, 2000.0])
        assert h.delta_star[-1] == pytest.approx(tab.steady.delta_star, rel=1e-9)


def test_elastic_gas_heats_for_ever():
    # alpha = 1: zeta* < 0 for every Delta* > 0, so T grows monotonically and Delta* -> 0
    h = homogeneous(1.0, 0.5, np.linspace(0, 200, 201))
    assert np.all(np.diff(h.T_ratio) > 0)
    # late times: dD/ds ~ -(pi/2) D^2 (leading order of zeta*/2 D at small D), so D ~ 2/(pi s)
    assert h.delta_star[-1] * np.pi * 200 / 2 == pytest.approx(1.0, rel=0.05)


def test_bad_input():
    with pytest.raises(ValueError, match="alpha"):
        homogeneous(-0.1, 1e-3, [0, 1])
    with pytest.raises(ValueError, match="delta_star0"):
        homogeneous(0.8, 0.0, [0, 1])
    with pytest.raises(ValueError, match="delta_star0"):
        homogeneous(0.8, 3.0, [0, 1])
    with pytest.raises(ValueError, match="s must"):
        homogeneous(0.8, 1e-3, [0, 2, 1])
    with pytest.raises(ValueError, match="s ="):
        homogeneous(0.8, 1e-3, [-1, 2])
