"""Linear stability against density (confgas.analysis.stability): the frozen mode matrix against the
linear equations written out, its Enskog pressure derivatives against finite differences of p*, the steady
state's stability and the transverse amplification against the shear mode's closed form."""

import math

import numpy as np
import pytest

from confgas.analysis import stability as st
from confgas.theory import TransportTable, enskog, shear_mode


def test_dilute_matrix_is_the_seed_linear_equations():
    tab, d, k = TransportTable(0.8), 0.05, 0.3
    c, a = tab(d), st.mode_matrix(tab, d, k)
    lam = c.zeta / 2 - c.eta * k * k
    # (2.18)-(2.20), (2.26)-(2.27), docs/hydrodynamics.md#linear-equations; products of O(1) numbers: 1e-13
    expected = np.array([[0, -1j * k, 0, 0],
                         [-0.5j * k, lam, 0, -0.5j * k],
                         [0, 0, lam, 0],
                         [-c.zeta - c.mu * k * k, -(1 + c.zeta1) * 1j * k, 0, -c.psi - c.kappa * k * k]])
    np.testing.assert_allclose(a, expected, atol=1e-13)


def test_enskog_pressure_derivatives_against_finite_differences():
    alpha, n, d, k = 0.7, 0.2, 0.08, 0.4
    tab = TransportTable(alpha, density=n)
    a = st.mode_matrix(tab, d, k)
    f = enskog.density_factors(n)

    def p_star(density, delta):   # p* at the normal solution's a2(Delta*)
        g = enskog.density_factors(density)
        return 1 + g.c1 * enskog.pressure(alpha, delta, tab(delta).a2)

    h = 1e-5
    # C_n = d(phi p*)/dphi at fixed T; C_T = p* + T dp*/dT with Delta* ∝ T^(-1/2): central differences, error O(h^2)
    c_n = (n * (1 + h) * p_star(n * (1 + h), d) - n * (1 - h) * p_star(n * (1 - h), d)) / (2 * h * n)
    c_t = p_star(n, d) + (p_star(n, d / math.sqrt(1 + h)) - p_star(n, d / math.sqrt(1 - h))) / (2 * h)
    assert a[1, 0] == pytest.approx(-0.5j * k * c_n, rel=1e-8)
    assert a[1, 3] == pytest.approx(-0.5j * k * c_t, rel=1e-8)
    assert f.c1 > 0.15   # the test is not a dilute one


@pytest.mark.parametrize("n", [0.0, 0.3])
def test_steady_state_is_linearly_stable(n):
    tab = TransportTable(0.7, density=n)
    for k in (0.05, 0.3, 1.0):
        lam_par, lam_perp = st.steady_rates(tab, k)
        assert lam_par < 0 and lam_perp == pytest.approx(-tab(tab.steady.delta_star).eta * k * k, rel=1e-12)


def test_transverse_amplification_is_the_shear_mode_maximum():
    tab = TransportTable(0.7, density=0.2)
    s = np.linspace(0, 60, 241)
    g = st.amplification(tab, 1e-3, 0.3, s)
    exact = shear_mode(0.7, 1e-3, 0.3, s, table=tab)
    # mode ODE at rtol 1e-10 against quadrature: 1e-7
    assert g["G_perp"] == pytest.approx(exact.max(), rel=1e-7) and g["G_perp"] > 10
    assert g["s_perp"] == s[np.argmax(exact)]
    assert g["G_par"] >= 1.0 - 1e-12   # the propagator starts at the identity


def test_bad_table_is_refused():
    with pytest.raises(ValueError, match="stability.densities"):
        st.check({"densities": [0.9]})
    with pytest.raises(ValueError, match="stability.alphas"):
        st.check({"alphas": [1.0]})
