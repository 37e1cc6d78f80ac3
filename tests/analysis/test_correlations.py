"""Mode rates fitted to time correlations (confgas.analysis.correlations)."""

import numpy as np
import pytest

from confgas.analysis.correlations import correlation, fit_rates, jackknife_rates
from confgas.theory import TransportTable, linear_modes, mode_rates


@pytest.mark.parametrize("density", [0.0, 0.05])
def test_fit_recovers_the_eigenvalues_from_the_exact_propagator(density):
    # at equilibrium the propagator is exactly the fitted forms (a sum of the generator's exponentials), so a
    # fit of linear_modes' curves (rtol 1e-10) returns the eigenvalues to ~1e-8; started 20 % off; bound 1e-6
    table = TransportTable(1.0, density=density) if density else TransportTable(1.0)
    k, s = 0.63, np.linspace(0, 30, 121)
    exact = mode_rates(1.0, 1e-12, k, table=table)
    c_rho = linear_modes(1.0, 1e-12, k, s, rho=1.0, table=table).rho.real
    c_perp = linear_modes(1.0, 1e-12, k, s, w_perp=1.0, table=table).w_perp.real
    off = mode_rates(1.0, 1e-12, 1.2 * k, table=table)
    got = fit_rates(s, c_rho, c_perp, off)
    np.testing.assert_allclose(got, [exact.frequency, exact.sound_damping, exact.heat_damping, -exact.shear],
                               rtol=1e-6)


def test_jackknife_errors_cover_the_truth_of_noisy_seeds():
    # 16 seeds of the exact curves plus independent noise (sd 0.02 per lag): the ensemble's fit is within
    # 4 jackknife standard errors of the exact rates (a Gaussian 4-sigma bound, the error itself estimated
    # from 16 seeds), and the errors are of the size the noise implies (not zero, not the rates themselves)
    table = TransportTable(1.0)
    k, s = 0.63, np.linspace(0, 30, 81)
    exact = mode_rates(1.0, 1e-12, k, table=table)
    c_rho = linear_modes(1.0, 1e-12, k, s, rho=1.0, table=table).rho.real
    c_perp = np.exp(exact.shear * s)
    rng = np.random.default_rng(3)
    noisy = lambda c: c + rng.normal(0.0, 0.02, size=(16, len(s)))   # noqa: E731
    got, err = jackknife_rates(s, noisy(c_rho), noisy(c_perp), exact)
    truth = np.array([exact.frequency, exact.sound_damping, exact.heat_damping, -exact.shear])
    assert np.all(np.abs(got - truth) < 4 * err), (got, truth, err)
    assert np.all((err > 1e-5) & (err < 0.3 * truth)), err


def test_correlation_of_a_pure_oscillation():
    # A(t) = exp(i w t): Re<A(t + lag) A*(t)>/<|A|^2> = cos(w lag) exactly (up to rounding)
    t = np.arange(2000) * 0.1
    series = np.exp(1j * 0.7 * t)[:, None]
    np.testing.assert_allclose(correlation(series, np.arange(5)), np.cos(0.7 * 0.1 * np.arange(5)), atol=1e-12)
