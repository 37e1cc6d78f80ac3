"""Homogeneous state beyond the first Sonine approximation (confgas.theory.sonine)."""

import math

import numpy as np
import pytest

from confgas.theory import closed_forms as cf
from confgas.theory import collision_integrals as ci
from confgas.theory import sonine as so
from confgas.theory import steady_state


def test_first_sonine_is_recovered_when_the_extra_terms_are_dropped():
    # K = 2 (no a3) with the products of Sonine coefficients dropped is the seed's theory:
    # (ap.5) and (ap.9) exactly (both are exact quadratures/closed forms: rounding only)
    rng = np.random.default_rng(1)
    for alpha, d, a2 in zip(rng.uniform(0.3, 1, 20), rng.uniform(0, 1.5, 20), rng.uniform(-0.3, 0.3, 20)):
        assert so.cooling_rate(alpha, d, [a2]) == pytest.approx(cf.zeta(alpha, d, a2), rel=1e-12, abs=1e-13)
        assert so.sonine_rates(alpha, d, [a2])[0] == pytest.approx(cf.sonine_rate(alpha, d, a2), rel=1e-11, abs=1e-12)
    for alpha in (0.5, 0.8):
        st, ref = so.steady_state(alpha, K=2), steady_state(alpha)
        assert st.delta_star == pytest.approx(ref.delta_star, rel=1e-12)
        assert st.a2 == pytest.approx(ref.a2, rel=1e-10)
        assert so.hcs(alpha, K=2).a2 == pytest.approx(cf.a2_hcs(alpha), rel=1e-10)


@pytest.mark.parametrize("a2", [0.2, -0.4])
def test_nonlinear_cooling_rate_of_hard_disks(a2):
    # Delta* = 0 without linearisation: zeta* = sqrt(2 pi)(1 - alpha^2)/2 (1 + 3 a2/16 + 9 a2^2/1024),
    # the inelastic-hard-sphere result (Brilliantov & Poeschel, Kinetic Theory of Granular Gases,
    # OUP 2004, ch. 7); the factor is <g^3> of the relative velocity and does not depend on d
    # (its linear part 3/16 is van Noije & Ernst's d-independent result)
    exact = cf.SQRT_2PI * (1 - 0.7**2) / 2 * (1 + 3 * a2 / 16 + 9 * a2**2 / 1024)
    assert so.cooling_rate(0.7, 0.0, [a2], linear=False) == pytest.approx(exact, rel=1e-12)


def test_elastic_maxwellian_is_stationary():
    # alpha = 1, Delta* = 0: the Maxwellian is the exact equilibrium, every collisional moment of it
    # vanishes (rounding only: the node sums cancel terms that grow like (j!)^2; measured
    # 3e-15, 5e-14, 6e-13, 1.5e-11 for j = 1..4, each >= 25x below the bound 1e-12 (j!)^2)
    mu = so.collisional_moments(1.0, 0.0, np.zeros(3))
    mu_bound = 1e-12 * np.array([1, 2, 6, 24]) ** 2
    np.testing.assert_array_less(np.abs(mu), mu_bound)


@pytest.mark.parametrize("K", [2, 3, 4, 5])
def test_elastic_hcs_is_the_maxwellian(K):
    # alpha = 1: the root a of F(0, a) = 0 is 0 up to the rounding of F, propagated through the
    # problem's condition (not a bound read off one CPU; AMD EPYC gave |a_4| = 4.7e-13 at K = 4).
    # With products dropped F is affine in a, F(a) = F0 + J a, so a = J^-1 (fvec - F0) with
    # |fvec| < 1e-12 (the solver's acceptance) and |F0| <= |R^-1| |dm|, dm_j = -mu_j + j zeta* m0_j
    # the moment rates of the Maxwellian, |mu_j| <= 1e-12 (j!)^2 (the bound above).
    mu_bound = 1e-12 * np.array([math.factorial(j) for j in range(1, K + 1)], float) ** 2
    m0, R = so._moment_map(K)
    j = np.arange(2, K + 1)
    dm_bound = mu_bound[1:] + j * mu_bound[0] * m0[2:]
    f0_bound = np.abs(np.linalg.inv(R[2:])) @ dm_bound
    f0 = so.sonine_rates(1.0, 0.0, np.zeros(K - 1))
    np.testing.assert_array_less(np.abs(f0), f0_bound)
    jac = np.array([so.sonine_rates(1.0, 0.0, e) - f0 for e in np.eye(K - 1)]).T   # exact: F is affine
    a_bound = np.abs(np.linalg.inv(jac)) @ (f0_bound + 1e-12)
    np.testing.assert_array_less(np.abs(so.hcs(1.0, K=K).a), a_bound)


@pytest.mark.parametrize("alpha", [0.5, 0.7, 0.9])
def test_steady_state_is_a_fixed_point(alpha):
    st = so.steady_state(alpha)
    assert st.zeta == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(so.sonine_rates(alpha, st.delta_star, st.a), 0.0, atol=1e-11)
    # the a3 correction moves Delta*_st by less than 0.5 % (the first-Sonine value is within 0.2 %
    # of it, see the report) and makes a2 more negative, towards the MD
    ref = steady_state(alpha)
    assert abs(st.delta_star / ref.delta_star - 1) < 5e-3
    assert st.a2 < ref.a2 < 0 and st.a3 < 0


def test_sonine_expansion_converges():
    # a2 at the steady state for K = 2, 3, 4 (alpha = 0.7): the second change is >= 4x smaller
    # than the first (measured 6x; K = 5 changes a2 by another 2e-4)
    a2 = [so.steady_state(0.7, K=k).a2 for k in (2, 3, 4)]
    steps = np.abs(np.diff(a2))
    assert steps[1] < steps[0] / 4


@pytest.mark.parametrize("alpha, d", [(0.7, 0.4), (0.5, 1.0)])
def test_collision_integrals_against_monte_carlo(mc_collision_integral, alpha, d):
    # every bilinear coefficient of mu_j (j = 1..3, trial functions 1, L2, L3) against a Monte
    # Carlo integration that uses the MD's collision routine and random impact directions
    polys = [np.array([1.0]), so.laguerre_coef(2), so.laguerre_coef(3)]
    for j in (1, 2, 3):
        C = so._moment_polynomials(j, 3)
        for i, hi in enumerate(polys):
            for k, hk in enumerate(polys):
                exact = ci.evaluate(C[i, k], alpha, d)
                mean, se = mc_collision_integral(
                    lambda cx, cy: [ci.radial(np.eye(j + 1)[j], cx * cx + cy * cy)],  # noqa: B023 (called here)
                    lambda x1, y1, x2, y2: [ci.radial(hi, x1**2 + y1**2) * ci.radial(hk, x2**2 + y2**2)],  # noqa: B023
                    alpha, d, samples=200_000, seed=10 * j + 3 * i + k)
                # 4.5 standard errors: 27 x 2 comparisons stay below a 1e-3 false-alarm rate
                assert abs(mean - exact) < 4.5 * se, (j, i, k, mean, se, exact)


def test_normal_solution_tends_to_hcs_and_steady_state():
    alpha = 0.8
    st, h = so.steady_state(alpha), so.hcs(alpha)
    cool = so.normal_solution(alpha, [1e-6, 0.5 * st.delta_star, st.delta_star * (1 - 1e-4)])
    heat = so.normal_solution(alpha, [st.delta_star * (1 + 1e-4), 0.3])
    # a(Delta*) = a_HCS + O(Delta*) (slope O(0.1-1), so 1e-6 gives ~1e-6), and a -> a_st with
    # |Delta* - Delta*_st| = 1e-4 Delta*_st (slope ~0.1: ~2e-6)
    np.testing.assert_allclose(cool[0], h.a, atol=2e-6)
    np.testing.assert_allclose(cool[2], st.a, atol=1e-5)
    np.testing.assert_allclose(heat[0], st.a, atol=1e-5)
    # K = 2 reproduces the first-Sonine normal solution of the table at Delta*_st/2 (docs/checkpoints.md: -0.0482806)
    assert so.normal_solution(alpha, [0.5 * steady_state(alpha).delta_star], K=2)[0, 0] == pytest.approx(
        -0.0482806, abs=2e-7)


def test_bad_input():
    with pytest.raises(ValueError, match="K"):
        so.steady_state(0.7, K=7)
    with pytest.raises(ValueError, match="alpha"):
        so.hcs(1.5)
    with pytest.raises(ValueError, match="delta_star"):
        so.normal_solution(0.7, [3.0])
    with pytest.raises(ValueError, match="one branch"):
        so.normal_solution(0.7, [0.1, 0.3])
