"""Closed forms against independent expressions: the seed's printed (ap.12), (ap.13), (ap.17)
(with the fixes of docs/corrections.md), a direct quadrature of the collision integral, and exact limits."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from confgas.theory import closed_forms as cf

rng = np.random.default_rng(1)
ALPHA = rng.uniform(0.05, 1.0, 200)
D = rng.uniform(0.0, 2.0, 200)
A2 = rng.uniform(-0.3, 0.5, 200)


def test_b0_b1_match_the_printed_appendix():
    # (ap.12), (ap.13) typed as printed in the seed; expanded forms must agree to round-off
    a, d = ALPHA, D
    b0 = (math.sqrt(2 * math.pi) * (5 + 3 * a**2 + 4 * d**2) * a * d - 3 + 4 * d**4 + a**2 + 2 * a**4
          - 4 * (1 - a**2 - 2 * d**2) + 2 * d**2 * (1 + 6 * a**2))
    b1 = (math.sqrt(math.pi / 2) * (2 - 4 * (1 - a) + 7 * a + 3 * a**3) * d
          - (85 + 4 * d**4 - 18 * (3 + 2 * a**2) * d**2 - (32 + 87 * a + 30 * a**3) * a
             - 4 * (6 * d**2 - (1 + a) * (31 - 15 * a))) / 16)
    np.testing.assert_allclose(cf.b0(a, d), b0, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(cf.b1(a, d), b1, rtol=1e-12, atol=1e-12)


def test_lambda_is_minus_chi_of_ap17_with_fixes():
    # (ap.17) with docs/corrections.md item 4 fixes: -4 D^2(32+15a2) -> -4 D^4(32+15a2) and the bracket
    a, d, x = ALPHA, D, A2
    chi = math.sqrt(math.pi) / 2**11 * (
        math.sqrt(2) * (30 * a**4 * (32 - x) - 5 * (544 + 7 * x) - 4 * d**4 * (32 + 15 * x)
                        - 64 * a * (16 + x) - 4 * (992 + 17 * x)
                        + 3 * a**2 * (928 + 43 * x + 12 * d**2 * (32 + 3 * x) + 20 * (32 - x))
                        + 6 * d**2 * (288 - 45 * x + 128 + 12 * x))
        + 512 * math.sqrt(math.pi) * d * (2 + 7 * a + 3 * a**3 - 4 * (1 - a)))
    np.testing.assert_allclose(cf.lam_coef(a, d, x), -chi, rtol=1e-11, atol=1e-12)


def test_z_coef_is_twice_seed_zeta1bar_prefactor_fixed():
    # (ap.15) bracket with prefactor pi^(1/2)/2^(21/2) equals Z/2 (docs/corrections.md item 3)
    a, d, x = ALPHA, D, A2
    zeta1bar = math.sqrt(math.pi) / 2**10.5 * (96 + 9 * x - 3 * a**2 * (32 + 3 * x) + d**2 * (64 + 30 * x))
    np.testing.assert_allclose(cf.z_coef(a, d, x), 2 * zeta1bar, rtol=1e-12)


@pytest.mark.parametrize("alpha, d", [(0.8, 0.0), (0.7, 0.3), (0.5, 1.0), (1.0, 0.2)])
def test_cooling_rate_from_the_collision_integral(alpha, d):
    """zeta* at a2 = 0 from a direct quadrature of the energy change per collision (docs/theory.md#the-delta-model)
    over the Maxwellian flux of normal relative speeds; units v0 = 1, l = 1.

    The pair flux density of approaching normal speeds g is (n^2 sigma/2) 2 pi g phi(g) with
    phi the N(0, v0^2) density, and zeta* = -dE/dt / (n T n sigma v0), T = 1/2."""
    phi = lambda g: math.exp(-g * g / 2) / math.sqrt(2 * math.pi)   # noqa: E731
    de = lambda g: 0.25 * (4 * d * d + 4 * alpha * d * g - (1 - alpha**2) * g * g)   # noqa: E731
    rate = quad(lambda g: math.pi * g * phi(g) * de(g), 0, np.inf, epsabs=1e-14)[0]
    assert cf.zeta(alpha, d, 0.0) == pytest.approx(-rate / 0.5, rel=1e-10)


def test_collision_rate_from_the_flux():
    # per-particle rate 2 pi sigma n <g Theta> = sqrt(2 pi) n sigma v0 for a Maxwellian
    flux = quad(lambda g: 2 * math.pi * g * math.exp(-g * g / 2) / math.sqrt(2 * math.pi), 0, np.inf)[0]
    assert cf.collision_rate(0.0) == pytest.approx(flux, rel=1e-12)


def test_partial_derivatives_by_finite_differences():
    # central differences, step 1e-6: truncation ~1e-12, round-off ~1e-10
    h = 1e-6
    a, d, x = ALPHA, D + 0.01, A2
    np.testing.assert_allclose(cf.zeta_d(a, d, x), (cf.zeta(a, d + h, x) - cf.zeta(a, d - h, x)) / (2 * h),
                               rtol=1e-7, atol=1e-8)
    np.testing.assert_allclose(cf.zeta_a(a, d), (cf.zeta(a, d, x + h) - cf.zeta(a, d, x - h)) / (2 * h),
                               rtol=1e-7, atol=1e-8)
    np.testing.assert_allclose(cf.sonine_rate_d(a, d, x),
                               (cf.sonine_rate(a, d + h, x) - cf.sonine_rate(a, d - h, x)) / (2 * h),
                               rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(cf.sonine_rate_a(a, d),
                               (cf.sonine_rate(a, d, x + h) - cf.sonine_rate(a, d, x - h)) / (2 * h),
                               rtol=1e-7, atol=1e-7)


def test_exact_limits():
    alpha = np.linspace(0.1, 1.0, 10)
    np.testing.assert_allclose(cf.zeta(alpha, 0.0, 0.0), math.sqrt(2 * math.pi) * (1 - alpha**2) / 2, rtol=1e-12)
    # a2_HCS is the fixed point of F at Delta* = 0 (docs/theory.md#sonine-coefficient-a2)
    np.testing.assert_allclose(cf.a2_hcs(alpha), cf.a2_quasi_steady(alpha, 0.0), rtol=1e-12, atol=1e-15)
    assert cf.lam_coef(1.0, 0.0, 0.0) == pytest.approx(math.sqrt(2 * math.pi), rel=1e-12)
    # Gaussian steady state zeroes zeta* at a2 = 0
    np.testing.assert_allclose(cf.zeta(alpha, cf.delta_st_gaussian(alpha), 0.0), 0.0, atol=1e-14)
    # psi = zeta*/2 - (D/2) dzeta*/dD (2.25)
    a, d, x, p = 0.8, 0.3, 0.05, 0.7
    assert cf.psi(a, d, x, p) == pytest.approx(cf.zeta(a, d, x) / 2 - d / 2 * cf.dzeta_total(a, d, x, p), rel=1e-13)


def test_sonine_relaxation_is_stable():
    # F_a < 0 for all relevant (alpha, D) (docs/theory.md#sonine-coefficient-a2): a2 relaxes; -1.44 at alpha = 0.8, D =
    # 0
    assert cf.sonine_rate_a(0.8, 0.0) == pytest.approx(-1.44, abs=0.005)
    aa, dd = np.meshgrid(np.linspace(0.3, 1.0, 15), np.linspace(0.0, 1.0, 21))
    assert np.all(cf.sonine_rate_a(aa, dd) < 0)
