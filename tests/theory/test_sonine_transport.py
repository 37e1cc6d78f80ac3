"""Chapman–Enskog coefficients from K-term Sonine solutions (confgas.theory.sonine_transport) and
the ``sonine`` flavour of TransportTable."""

import math

import numpy as np
import pytest

from confgas.theory import TransportTable
from confgas.theory import closed_forms as cf
from confgas.theory import collision_integrals as ci
from confgas.theory import normal_solutions as ns
from confgas.theory import sonine_transport as st

ETA0, KAPPA0 = 1 / (2 * cf.SQRT_2PI), 2 / cf.SQRT_2PI   # elastic first-Sonine values (docs/checkpoints.md)


def test_one_term_reproduces_the_seed_equations():
    # K = 1: d eta*/ds, d kappa*/ds, d mu*/ds of the projected equations equal (ap.6)-(ap.8) with the
    # collision frequencies of docs/theory.md#collision-frequencies (derived independently, symbolically) at random
    # states;
    # both sides are exact arithmetic: rounding only
    rng = np.random.default_rng(3)
    for alpha, d, a2, p in zip(rng.uniform(0.4, 1, 12), rng.uniform(0, 1, 12), rng.uniform(-0.2, 0.2, 12),
                               rng.uniform(-0.5, 0.5, 12)):
        ce = st.SonineCE(alpha, 1)
        eta, kappa, mu = rng.uniform(0.1, 1, 3)
        ell_eta, ell_heat = ce.one["shear"][2][0], ce.one["heat"][2][0]
        e = (np.array([eta / ell_eta]), np.array([kappa / ell_heat]), np.array([mu / ell_heat]))
        z, dz = cf.zeta(alpha, d, a2), cf.dzeta_total(alpha, d, a2, p)
        rates = ce.rates(d, [a2], [p], z, dz, *e)
        ref = ns.rhs_s(alpha, d, [a2, p, eta, kappa, mu, 0.0])[2:5]
        got = [ell_eta * rates[0][0], ell_heat * rates[1][0], ell_heat * rates[2][0]]
        np.testing.assert_allclose(got, ref, rtol=1e-11, atol=1e-12)


def test_elastic_hard_disks_three_terms():
    # alpha = 1, Delta* = 0: eta/eta_1 = 1.022 and kappa/kappa_1 = 1.029 for hard disks, the
    # converged Sonine expansion (Gass, J. Chem. Phys. 54, 1898 (1971)); three terms are within
    # 3e-4 of convergence for hard spheres (Chapman & Cowling), so 1e-3 covers rounding of the
    # quoted values and the truncation
    for K, tol_eta, tol_kappa in ((3, 1e-3, 1e-3),):
        ce = st.SonineCE(1.0, K)
        eta, kappa, mu = ce.coefficients(*ce.fixed_point(0.0, [0.0], [0.0], 0.0, 0.0))
        assert eta / ETA0 == pytest.approx(1.022, abs=tol_eta)
        assert kappa / KAPPA0 == pytest.approx(1.029, abs=tol_kappa)
        assert mu == 0.0   # no density-gradient heat flux in a Maxwellian gas (source -h' = 0)
    # and the expansion increases monotonically towards it (1 < 2 terms < 3 terms)
    ratios = [st.SonineCE(1.0, K).coefficients(*st.SonineCE(1.0, K).fixed_point(0.0, [0.0], [0.0], 0.0, 0.0))[0]
              for K in (1, 2, 3)]
    assert ratios[0] < ratios[1] < ratios[2]


@pytest.mark.parametrize("sector, K, n_a", [
    ("shear", 2, 1), ("heat", 2, 1),
    pytest.param("shear", 3, 2, marks=pytest.mark.slow), pytest.param("heat", 3, 2, marks=pytest.mark.slow)])
def test_collision_matrices_against_monte_carlo(mc_collision_integral, sector, K, n_a):
    # Lambda[k', k] on f0 = phi (1 + a2 L2 [+ a3 L3]): every part (h = 1, L2 [, L3]) against a Monte
    # Carlo integration with the MD's collision routine (4.5 standard errors: <= 27 comparisons each)
    alpha, d = 0.7, 0.4
    C = st.collision_matrices(sector, K, n_a)
    polys = st.radial_parts(sector, K)
    for j, h in enumerate(st._h_polys(n_a)):
        for kp, p in enumerate(polys):
            for k, q in enumerate(polys):
                exact = -ci.evaluate(C[j, kp, k], alpha, d)
                mean, se = mc_collision_integral(
                    lambda cx, cy: st._trial(sector, p, cx, cy),  # noqa: B023 (called in this iteration)
                    lambda x1, y1, x2, y2: [ci.radial(h, x1**2 + y1**2) * b + a * ci.radial(h, x2**2 + y2**2)  # noqa: B023
                                            for a, b in zip(st._trial(sector, q, x1, y1),  # noqa: B023
                                                            st._trial(sector, q, x2, y2))],  # noqa: B023
                    alpha, d, samples=200_000, seed=100 * j + 10 * kp + k)
                assert abs(mean - exact) < 4.5 * se, (sector, j, kp, k, mean, se, exact)


def test_steady_eta_of_the_seed_and_beyond():
    # terms = 1 on the first-Sonine homogeneous state (K_hom = 2) is docs/theory.md#limiting-values's eta_st = 1/(2
    # nu_eta)
    ref = ns.steady_state(0.7)
    assert st.steady_eta(0.7, K_hom=2, terms=1) == pytest.approx(ref.y[2], rel=1e-10)
    # more terms raise eta_st by 2-4 % (docs/approximations.md: MD runs 2-3 % above the first-Sonine value)
    ratio = st.steady_eta(0.7, K_hom=3, terms=3) / ref.y[2]
    assert 1.01 < ratio < 1.05


@pytest.fixture(scope="module")
def tables():
    kw = dict(points=400, delta_range=(0.0, 0.3))
    return TransportTable(0.8, **kw), TransportTable(0.8, sonine=2, **kw)


def test_sonine_table_flavour(tables):
    first, second = tables
    d_st = first.steady.delta_star
    # the homogeneous part and zeta_1 are the seed's in both flavours (two ODE solutions at
    # rtol 1e-12 with different step sequences, and 400-point tables: 1e-8)
    d = np.array([1e-6, 0.5 * d_st, d_st, 0.25])
    c1, c2 = first(d), second(d)
    for field in ("a2", "da2", "zeta", "psi", "zeta1"):
        np.testing.assert_allclose(getattr(c1, field), getattr(c2, field), rtol=1e-8, atol=1e-12)
    # at both ends the ODE solution meets the algebraic fixed points (HCS and steady state):
    ce = st.SonineCE(0.8, 2)
    for dd, y6 in ((0.0, ns.hcs_point(0.8)), (d_st, first.steady.y)):
        z, dz = cf.zeta(0.8, dd, y6[0]), cf.dzeta_total(0.8, dd, y6[0], y6[1])
        expect = ce.coefficients(*ce.fixed_point(dd, [y6[0]], [y6[1]], z, dz))
        got = second(max(dd, 1e-9))
        # Delta* = 1e-9 instead of 0: slopes O(1) give 1e-9; the steady value sits in the gap
        np.testing.assert_allclose([got.eta, got.kappa, got.mu], expect, rtol=1e-7, atol=1e-9)
    # and between them the two-term coefficients differ from the first-Sonine ones by a few %
    assert np.all(np.abs(c2.eta / c1.eta - 1) < 0.05) and np.all(c2.eta > c1.eta)


def test_sonine_option_is_validated():
    with pytest.raises(ValueError, match="sonine"):
        TransportTable(0.8, sonine=4, cache=False)
    with pytest.raises(ValueError, match="sonine"):
        st.SonineCE(0.8, 0)
    assert math.isfinite(st.SonineCE(0.8, 3).collision("shear", 0.2, [0.0])[0, 0])


def test_linear_modes_refuse_a_higher_sonine_table(tables):
    # linear_modes integrates the first-Sonine transport ODEs along Delta*(s) itself: a sonine = 2
    # table would only set their initial values, so it is refused rather than silently mixed
    from confgas.theory import linear_modes, shear_mode

    with pytest.raises(ValueError, match="table.sonine"):
        linear_modes(0.8, 0.05, 0.2, [0.0, 1.0], w_perp=1e-3, table=tables[1])
    # shear_mode reads eta* from the table: in the steady state it decays as exp(-eta*_2 k^2 s)
    d_st, k, s = tables[1].steady.delta_star, 0.3, np.array([0.0, 5.0])
    w = shear_mode(0.8, d_st, k, s, table=tables[1])
    assert abs(w[-1]) == pytest.approx(math.exp(-tables[1].steady.y[2] * k * k * 5.0), rel=1e-6)
