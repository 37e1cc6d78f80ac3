"""Linear modes: shear mode vs its closed form (3.1), exact structure, extremes, bad input."""

import warnings

import numpy as np
import pytest

from confgas.theory import TransportTable, homogeneous, linear_modes, shear_mode


@pytest.mark.parametrize("alpha, d0, k", [(0.9, 1e-3, 0.2), (0.9, 1.0, 0.05), (0.7, 7.0711e-5, 0.6283),
                                          (0.99, 1e-2, 2.0), (1.0, 0.3, 0.5)])
def test_shear_mode_matches_closed_form(alpha, d0, k):
    s = np.linspace(0, 100, 11)
    m = linear_modes(alpha, d0, k, s, w_perp=1e-4, rho=1e-3)
    closed = shear_mode(alpha, d0, k, s, 1e-4)
    # ODE at rtol 1e-10 vs quadrature at 1e-11 of the table's eta*: agreement ~1e-9 relative,
    # down to the solver's absolute floor (1e-13 of the initial amplitude)
    np.testing.assert_allclose(m.w_perp, closed, rtol=1e-8, atol=1e-12 * 1e-4)


def test_k_zero_transverse_velocity_is_constant_in_real_units():
    # u = v0_H w and v0_H ∝ 1/Delta*: a k = 0 perturbation keeps u fixed (Sec. 3)
    s = np.linspace(0, 50, 6)
    m = linear_modes(0.8, 1e-3, 0.0, s, w_perp=1e-3)
    np.testing.assert_allclose(m.w_perp.real / m.delta_star, 1e-3 / 1e-3, rtol=1e-9)


def test_modes_decouple_and_are_linear():
    s = np.linspace(0, 80, 41)
    kw = dict(alpha=0.9, delta_star0=1e-3, k=0.2, s=s)
    a = linear_modes(**kw, rho=1e-3)
    b = linear_modes(**kw, theta=-1e-3, w_par=2e-3j)
    ab = linear_modes(**kw, rho=1e-3, theta=-1e-3, w_par=2e-3j)
    for f in ("rho", "w_par", "theta"):
        np.testing.assert_allclose(getattr(ab, f), getattr(a, f) + getattr(b, f), atol=1e-12)
    assert np.all(a.w_perp == 0)          # transverse mode decoupled (2.26)


def test_homogeneous_reference_is_shared():
    s = np.linspace(0, 60, 7)
    m = linear_modes(0.75, 1e-3, 0.3, s, rho=1e-3)
    h = homogeneous(0.75, 1e-3, s)
    np.testing.assert_allclose(m.delta_star, h.delta_star, rtol=1e-9)
    np.testing.assert_allclose(m.tau, h.tau, rtol=1e-9)


def test_heating_branch_is_stable_for_shear():
    # Sec. 3: Delta* > Delta*_st gives zeta* < 0, so lambda_perp < 0 at every k
    s = np.linspace(0, 100, 101)
    m = linear_modes(0.9, 1.0, 0.01, s, w_perp=1e-3)
    assert np.all(m.lambda_perp < 0)
    assert np.all(np.diff(np.abs(m.w_perp)) < 0)


@pytest.mark.parametrize("alpha", [0.3, 0.6, 0.99, 1.0])
@pytest.mark.parametrize("d0", [1e-8, 1e-3, 0.5, 2.0])
@pytest.mark.parametrize("k", [1e-3, 0.5, 2.0])
def test_extremes_are_finite_and_silent(alpha, d0, k):
    s = np.linspace(0, 40, 9)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = linear_modes(alpha, d0, k, s, rho=1e-3, w_par=1e-3, w_perp=1e-3, theta=-1e-3)
    # no bound on growth here: from Delta*(0) = 1e-8 the scaled velocity of a k -> 0 mode grows by
    # Delta*(s)/Delta*(0) ~ 1e7 (u is constant, v0_H falls) and strong inelasticity clusters
    for f in (m.rho, m.w_par, m.w_perp, m.theta, m.delta_star):
        assert np.all(np.isfinite(f))


def test_bad_input():
    s = [0, 1]
    with pytest.raises(ValueError, match="alpha"):
        linear_modes(0.0, 1e-3, 0.1, s)
    with pytest.raises(ValueError, match="alpha"):
        linear_modes(1.01, 1e-3, 0.1, s)
    with pytest.raises(ValueError, match="delta_star0"):
        linear_modes(0.8, -1e-3, 0.1, s)
    with pytest.raises(ValueError, match="k ="):
        linear_modes(0.8, 1e-3, -0.1, s)
    with pytest.raises(ValueError, match="k ="):
        linear_modes(0.8, 1e-3, float("inf"), s)


def test_k_perp_along_the_trajectory():
    # lambda_perp changes sign where k_perp(s) crosses k (3.2)-(3.3)
    s = np.linspace(0, 200, 2001)
    m = linear_modes(0.9, 1e-3, 0.2, s, w_perp=1e-4)
    assert m.k_perp[0] == pytest.approx(0.756553, abs=1e-6)
    i = np.argmax(m.lambda_perp < 0)
    assert m.k_perp[i - 1] >= 0.2 >= m.k_perp[i]
    assert m.k_perp[-1] < 1e-3


def test_k_perp_vanishes_at_the_steady_state():
    tab = TransportTable(0.8)
    assert tab(tab.steady.delta_star).k_perp < 1e-6
    assert tab(0.3).k_perp == 0.0                     # heating branch: no growing band


def test_amplitudes_stack_the_fields_in_mode_order():
    from confgas.theory.linear import MODE_FIELDS

    m = linear_modes(0.9, 1e-3, 0.2, np.linspace(0, 5, 6), rho=1e-3, w_perp=2e-3j, theta=-1e-3)
    a = m.amplitudes()
    assert a.shape == (6, 4)
    for j, f in enumerate(MODE_FIELDS):
        np.testing.assert_array_equal(a[:, j], getattr(m, f))


@pytest.mark.parametrize("density", [0.0, 0.05, 0.3])
def test_long_wave_sound_speed_is_the_thermodynamic_one(density):
    # Independent of the kinetic theory: the adiabatic sound speed of hard disks from their equation of state,
    # c^2 = (T/m)[(d(beta p)/dn)_T + Z^2/c_v] with c_v = 1 (2D), Z = beta p/n = 1 + 2 phi chi,
    # (d(beta p)/dn)_T = 1/S(0); the dilute c^2 = 2T/m is omega = k on the s axis. At k = 1e-3 dispersion and
    # damping shift omega/k by O(k^2) ~ 1e-6 relative: bound 1e-5.
    from confgas.theory import mode_rates
    from confgas.theory.enskog import density_factors, structure_factor_zero

    k = 1e-3
    table = TransportTable(1.0, density=density) if density else TransportTable(1.0)
    r = mode_rates(1.0, 1e-12, k, table=table)
    if density:
        z = 1 + 2 * density_factors(density).c1
        expected = np.sqrt((1 / structure_factor_zero(density) + z ** 2) / 2)
    else:
        expected = 1.0
    assert r.frequency / k == pytest.approx(expected, rel=1e-5)
    assert r.sound_damping > 0 and r.heat_damping > 0 and r.shear < 0


@pytest.mark.parametrize("alpha, density", [(1.0, 0.0), (1.0, 0.05), (0.7, 0.0)])
def test_mode_rates_generate_the_linear_modes_in_a_steady_state(alpha, density):
    # In a steady state Delta* stays, so linear_modes (ODE with the homogeneous trajectory, rtol 1e-10) must be
    # exp(M s) of the frozen generator: agreement to ~1e-9 of the unit amplitude; bound 1e-7
    from scipy.linalg import expm

    from confgas.analysis.fluctuations import reference_delta_star
    from confgas.theory import mode_rates

    table = TransportTable(alpha, density=density) if density else TransportTable(alpha)
    d, k, s = reference_delta_star(alpha), 0.9, np.array([0.0, 2.0, 7.5, 20.0])
    r = mode_rates(alpha, d, k, table=table)
    m = linear_modes(alpha, d, k, s, rho=1.0, theta=0.3, w_perp=0.5, table=table).amplitudes()
    expected = np.array([expm(r.matrix * x) @ np.array([1.0, 0.0, 0.5, 0.3]) for x in s])
    np.testing.assert_allclose(m, expected, atol=1e-7)
    # and the eigenvalues are those of the generator: sound pair, heat mode, shear
    eig = np.linalg.eigvals(r.matrix)
    for z in (r.sound, r.sound.conjugate(), r.heat, r.shear):
        assert np.min(np.abs(eig - z)) < 1e-12 * np.max(np.abs(eig)), (z, eig)


def test_mode_rates_refuse_bad_input():
    from confgas.theory import mode_rates

    with pytest.raises(ValueError, match="delta_star"):
        mode_rates(0.9, -1.0, 0.5)
    with pytest.raises(ValueError, match="k"):
        mode_rates(0.9, 0.1, -0.5)
