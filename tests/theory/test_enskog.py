"""Enskog theory of the Delta model (confgas.theory.enskog) against independent results: the symbolic
derivation, a Monte Carlo of the collision integrals with the MD's collision rule, Garzó & Dufty's
inelastic hard disks (Delta* = 0), Gass's elastic Enskog disks, the exact virial coefficients of hard
disks, the dilute limit, and two methods for the shear mode."""

import math

import numpy as np
import pytest
import sympy as sp

from confgas.theory import TransportTable, homogeneous, linear_modes, shear_mode
from confgas.theory import closed_forms as cf
from confgas.theory import enskog as en
from confgas.theory.enskog_derivation import A2, ALPHA, DELTA, P, derive

R = math.sqrt(2 / math.pi)
CLOSED = {"pressure": en.pressure, "eta_source": en.eta_source, "eta_transfer": en.eta_transfer,
          "bulk_viscosity": en.bulk_viscosity, "zeta_u": en.zeta_u, "kappa_source": en.kappa_source,
          "mu_source": en.mu_source, "kappa_gradient": en.kappa_gradient, "kappa_transfer": en.kappa_transfer}


@pytest.fixture(scope="module")
def derived():
    return derive()


def _call(f, a, d, a2, p):
    return f(a, d, a2, p) if f.__code__.co_argcount == 4 else f(a, d, a2)


def test_derivation_reproduces_the_dilute_collision_rate_and_cooling_rate(derived):
    # the engine's normalisation and its a2 terms against docs/theory.md (closed_forms, tested there independently)
    assert sp.simplify(derived["collision_rate"] - sp.sqrt(2 * sp.pi) * (1 - A2 / 16)) == 0
    for a, d, a2 in [(0.7, 0.3, 0.1), (0.2, 1.5, -0.2), (1.0, 0.05, 0.0)]:
        # O(1) sums of a few terms: 1e-13 is 500 roundings
        assert float(derived["zeta"].subs({ALPHA: a, DELTA: d, A2: a2})) == pytest.approx(cf.zeta(a, d, a2), abs=1e-13)


@pytest.mark.parametrize("name", sorted(CLOSED))
def test_closed_forms_match_the_derivation(derived, name):
    rng = np.random.default_rng(3)
    for a, d, a2, p in zip(rng.uniform(0.1, 1, 6), rng.uniform(0, 2, 6), rng.uniform(-0.3, 0.5, 6),
                           rng.uniform(-1, 1, 6)):
        ref = float(derived[name].subs({ALPHA: a, DELTA: d, A2: a2, P: p}))
        # polynomials of degree <= 5 with O(1) terms: rounding ~1e-15 relative to their largest term (< 50)
        assert _call(CLOSED[name], a, d, a2, p) == pytest.approx(ref, rel=1e-12, abs=1e-12)


def test_shear_viscosity_takes_half_the_bulk_viscosity(derived):
    # the gradient transfer of the shear stress is gamma/2 (GD99's d/(d + 2) gamma, d = 2), also with Delta
    assert sp.simplify(derived["eta_gradient"] - derived["bulk_viscosity"] / 2) == 0


def test_inelastic_hard_disk_limit_is_garzo_dufty():
    # Garzo & Dufty, PRE 59, 5895 (1999), d = 2, Delta* = 0 (eta0* = 1/(2 sqrt(2 pi)) converts their units)
    eta0 = 1 / (2 * math.sqrt(2 * math.pi))
    for a in (0.3, 0.6, 0.9, 1.0):
        for a2 in (-0.02, 0.0, 0.05):
            assert en.eta_source(a, 0.0, a2) == pytest.approx(-(1 + a) * (1 - 3 * a) / 4, abs=1e-15)
            assert en.eta_transfer(a, 0.0, a2) == pytest.approx((1 + a) / 2, abs=1e-15)
            gamma = 8 / math.pi * (1 + a) * (1 - a2 / 16)
            assert en.bulk_viscosity(a, 0.0, a2) / eta0 == pytest.approx(gamma, rel=1e-14)
            assert en.kappa_transfer(a, 0.0, a2) == pytest.approx(0.75 * (1 + a), abs=1e-15)
            assert en.zeta_u(a, 0.0, a2) == pytest.approx(-1.5 * (1 - a * a), abs=1e-15)
            assert en.pressure(a, 0.0, a2) == pytest.approx(1 + a, abs=1e-15)


@pytest.mark.parametrize("density", [0.05, 0.2, 0.4])
def test_elastic_limit_is_gass(density):
    # Gass, J. Chem. Phys. 54, 1898 (1971): first-Sonine Enskog disks, relative to the dilute values.
    # Delta* = 1e-9 makes the Delta terms < 1e-8; the table's interpolation error is < 1e-8 (measured by it)
    f = en.density_factors(density)
    dense, dilute = TransportTable(1.0, density=density)(1e-9), TransportTable(1.0)(1e-9)
    eta = 1 / f.chi + 2 * f.phi + (1 + 8 / math.pi) * f.phi**2 * f.chi
    kappa = 1 / f.chi + 3 * f.phi + (9 / 4 + 4 / math.pi) * f.phi**2 * f.chi
    assert dense.eta / dilute.eta == pytest.approx(eta, rel=1e-7)
    assert dense.kappa / dilute.kappa == pytest.approx(kappa, rel=1e-7)
    assert dense.pressure == pytest.approx(1 + 2 * f.phi * f.chi, rel=1e-7)


def test_henderson_has_the_exact_hard_disk_virial_coefficients():
    # beta p/n = 1 + 2 phi chi = 1 + B2' phi + B3' phi^2 + ...: B2' = 2 exactly, B3' = 16 (4/3 - sqrt(3)/pi)/4
    # = 3.12802 for hard disks; Henderson gives 2 (25/16) = 3.125 (0.1 %), by third differences at small phi
    x = sp.Symbol("phi")
    series = sp.series(1 + 2 * x * en.CONTACT_VALUES["henderson"].chi(x), x, 0, 3).removeO()
    assert series.coeff(x, 1) == 2
    assert float(series.coeff(x, 2)) == pytest.approx(4 * (4 / 3 - math.sqrt(3) / math.pi), rel=2e-3)
    h = 1e-3
    # the logarithmic derivative against a central difference of chi (error O(h^2) ~ 1e-6)
    cv = en.CONTACT_VALUES["henderson"]
    for phi in (0.05, 0.3):
        num = phi * (math.log(cv.chi(phi + h)) - math.log(cv.chi(phi - h))) / (2 * h)
        assert cv.dlog(phi) == pytest.approx(num, rel=1e-5)


ALPHA_MC, D_MC = 0.7, 0.3


def _mc_cases():
    """(name, psi, weights(c1x, c1y, c2x, c2y, nx, ny)) with a2 = p = 0: each closed form as
    < Theta |g_n| sum_i w_i [psi_i(V1') - psi_i(V1)] > (docs/enskog.md#collisional-integrals)."""
    pi = math.pi
    vel = lambda cx, cy: [cx, cy]   # noqa: E731  psi = V: V1' - V1 = K n^
    heat = lambda cx, cy: [cx * ((cx**2 + cy**2) / 2 - 1)]   # noqa: E731
    g_n = lambda c1x, c1y, c2x, c2y, nx, ny: (c1x - c2x) * nx + (c1y - c2y) * ny   # noqa: E731

    def transfer_eta(c1x, c1y, c2x, c2y, nx, ny):
        return [8 / pi * ny * (c1x * c1y + c2x * c2y), 0 * nx]

    def gradient_kappa(c1x, c1y, c2x, c2y, nx, ny):
        gx, gy = (c1x + c2x) / 2, (c1y + c2y) / 2
        w = -16 / pi**2 * (gx * nx + gy * ny) * nx * (gx * (c1x - c2x) + gy * (c1y - c2y))
        return [w, 0 * w]

    def transfer_kappa(c1x, c1y, c2x, c2y, nx, ny):
        s = c1x * ((c1x**2 + c1y**2) / 2 - 1) + c2x * ((c2x**2 + c2y**2) / 2 - 1)
        gn = (c1x + c2x) / 2 * nx + (c1y + c2y) / 2 * ny
        return [8 / pi * nx * gn * nx * s, 8 / pi * ny * gn * nx * s]

    return [
        ("pressure", vel, lambda *c: [2 / pi * c[4], 2 / pi * c[5]]),
        ("eta_source", lambda cx, cy: [cx * cy], lambda *c: [16 / pi * c[5] * c[2]]),
        ("eta_transfer", vel, transfer_eta),
        ("bulk_viscosity", vel, lambda *c: [-2 / pi**2 * c[4] * g_n(*c), -2 / pi**2 * c[5] * g_n(*c)]),
        ("zeta_u", lambda cx, cy: [(cx**2 + cy**2) / 2], lambda *c: [-4 / pi * g_n(*c)]),
        ("kappa_source", heat, lambda *c: [-4 / pi * c[4] * (2 * (c[2]**2 + c[3]**2) - 2)]),
        ("mu_source", heat, lambda *c: [-8 / pi * c[4]]),
        ("kappa_gradient", vel, gradient_kappa),
        ("kappa_transfer", vel, transfer_kappa),
    ]


@pytest.mark.parametrize("name, psi, weights", _mc_cases(), ids=[c[0] for c in _mc_cases()])
def test_collision_integrals_against_monte_carlo_with_the_md_rule(mc_collision_integral, name, psi, weights):
    mean, se = mc_collision_integral(psi, weights, ALPHA_MC, D_MC, samples=600_000, seed=11, with_normal=True)
    # 5 standard errors of the 6e5-sample mean (fixed seed; a wrong term is typically > 10 s.e.)
    assert _call(CLOSED[name], ALPHA_MC, D_MC, 0.0, 0.0) == pytest.approx(mean, abs=5 * se)


@pytest.mark.parametrize("alpha", [0.5, 0.9])
def test_vanishing_density_is_the_dilute_table(alpha):
    dense, dilute = TransportTable(alpha, density=1e-14), TransportTable(alpha)
    d = np.array([1e-6, 0.01, 0.9 * dilute.steady.delta_star, 1.3 * dilute.steady.delta_star, 0.5, 1.5])
    a, b = dense(d), dilute(d)
    for f in ("a2", "zeta", "eta", "kappa", "mu", "zeta1", "psi", "k_perp"):
        # the dilute columns are the dilute table itself; the corrections are O(phi) terms, phi = 8e-15 times O(10)
        np.testing.assert_allclose(getattr(a, f), getattr(b, f), rtol=1e-10, atol=1e-10 * np.abs(getattr(b, f)).max(),
                                   err_msg=f)
    assert np.all(a.pressure - 1 < 1e-13) and np.all(a.bulk_viscosity < 1e-27)
    assert TransportTable(alpha, density=0.0).key == dilute.key   # the dilute table itself


def test_homogeneous_state_runs_on_the_enskog_clock():
    # the Enskog homogeneous equations are the dilute ones with every rate times chi
    tab = TransportTable(0.7, density=0.2)
    chi = tab.factors.chi
    s = np.linspace(0, 10, 6)
    dense, dilute = homogeneous(0.7, 1e-3, s, table=tab), homogeneous(0.7, 1e-3, chi * s)
    np.testing.assert_allclose(dense.delta_star, dilute.delta_star, rtol=1e-8)   # two ODE solves at rtol 1e-10
    np.testing.assert_allclose(dense.tau, dilute.tau, rtol=1e-8)
    assert tab.steady.delta_star == TransportTable(0.7).steady.delta_star


def test_shear_mode_ode_and_quadrature_agree_at_finite_density():
    tab = TransportTable(0.7, density=0.2)
    s = np.linspace(0, 30, 16)
    m = linear_modes(0.7, 1e-3, 0.5, s, w_perp=1.0, rho=1e-3, table=tab)
    # ODE at rtol 1e-10 against quad at 1e-11: their difference bounds both
    np.testing.assert_allclose(m.w_perp.real, shear_mode(0.7, 1e-3, 0.5, s, table=tab), rtol=1e-7)
    # the marginal wavenumber: lambda_perp = 0 at k_perp
    c = tab(m.delta_star[5])
    assert c.zeta / 2 - c.eta * c.k_perp**2 == pytest.approx(0.0, abs=1e-14)


def test_torquato_is_henderson_below_freezing_and_diverges_at_random_close_packing():
    # Torquato's closure (PRE 51, 3170 (1995)): Henderson's chi up to phi_f = 0.69, continuous there, then a simple
    # pole at phi_c = 0.82; its logarithmic derivative against a central difference on each branch (O(h^2): 1e-5)
    t, h = en.CONTACT_VALUES["torquato"], en.CONTACT_VALUES["henderson"]
    for phi in (0.04, 0.3, 0.6, en.PHI_FREEZE):
        assert t.chi(phi) == h.chi(phi) and t.dlog(phi) == h.dlog(phi)
    assert t.chi(en.PHI_FREEZE + 1e-9) == pytest.approx(h.chi(en.PHI_FREEZE), rel=1e-7)
    for phi in (0.7, 0.75, 0.8):
        assert t.chi(phi) * (en.PHI_RCP - phi) == pytest.approx(t.chi(0.7) * (en.PHI_RCP - 0.7), rel=1e-12)
    step = 1e-5
    for phi in (0.3, 0.75, 0.805):
        num = phi * (math.log(t.chi(phi + step)) - math.log(t.chi(phi - step))) / (2 * step)
        assert t.dlog(phi) == pytest.approx(num, rel=1e-5)
    assert np.array_equal(t.chi(np.array([0.3, 0.75])), [t.chi(0.3), t.chi(0.75)])   # elementwise on cells
    assert h.phi_max == en.PHI_MAX == 0.5 and en.PHI_FREEZE < t.phi_max < en.PHI_RCP


def test_bad_density_and_closure_are_refused():
    with pytest.raises(ValueError, match="density"):
        TransportTable(0.7, density=-0.1)
    with pytest.raises(ValueError, match="density"):
        TransportTable(0.7, density=0.7)        # phi = 0.55 > PHI_MAX
    with pytest.raises(ValueError, match="contact"):
        TransportTable(0.7, density=0.1, contact="carnahan")
