"""The heating branch far out: large-Delta* expansion, breakdown points, the d_far range."""

import numpy as np
import pytest

from confgas.theory import TransportTable
from confgas.theory import closed_forms as cf
from confgas.theory import heating_tail as ht
from confgas.theory import normal_solutions as ns

ALPHAS = (0.3, 0.7, 1.0)


def exact(alpha, d):
    """The closed forms and the algebraic fixed point at (d, a2 on F = 0, p = da2/dD)."""
    a2, p = ht.slaved_state(alpha, d)
    y = ns.fixed_point(alpha, d, a2, p)
    r_eta, r_kappa, r_mu = ht.damping_rates(alpha, d)
    c_eps = 0.5 * (3 * cf.zeta(alpha, d, a2) - cf.lam_coef(alpha, d, a2) + 4 * cf.z_coef(alpha, d, a2) * (1 + a2)
                   - cf.z_coef(alpha, d, a2) * d * p)
    return dict(a2=a2, p=p, zeta=cf.zeta(alpha, d, a2), r_eta=r_eta, r_kappa=r_kappa, r_mu=r_mu, c_eps=c_eps,
                eta=y[2], kappa=y[3], mu=y[4], eps=y[5])


@pytest.mark.parametrize("alpha", ALPHAS)
def test_expansion_converges_to_the_closed_forms(alpha):
    """Each leading-order formula has relative error O(1/Delta*) (the first neglected term), so
    the error must fall by >= 5 from Delta* = 1e3 to 1e4 (10 expected, less where the next term
    still contributes at 1e3: measured 7.6-990) and be below 2e-2 at 1e4 (error C/Delta*: the
    neglected coefficients C measured <= 111, for eps at alpha = 0.3)."""
    e3 = {k: abs(v / exact(alpha, 1e3)[k] - 1) for k, v in ht.asymptotic(alpha, 1e3).items()}
    e4 = {k: abs(v / exact(alpha, 1e4)[k] - 1) for k, v in ht.asymptotic(alpha, 1e4).items()}
    for k in e3:
        assert e4[k] < 2e-2, (k, e4[k])
        assert e4[k] < e3[k] / 5 or e4[k] < 1e-10, (k, e3[k], e4[k])


@pytest.mark.parametrize("alpha", ALPHAS)
def test_expansion_solves_the_transport_odes(alpha):
    """The expansion of eta*, kappa*, mu*, eps is the solution regular at infinity: the residual
    of (zeta* D/2) dY/dD = G(D, Y) (docs/theory.md#normal-solutions, normal_solutions.rhs_s), relative to the source
    term
    of each equation, is O(1/Delta*): below C/Delta* with one C = 200 at both 1e3 and 1e4 (the
    neglected coefficients, as above: measured <= 2 for eta*, kappa*, mu*, 123 for eps)."""
    for d in (1e3, 1e4):
        a = ht.asymptotic(alpha, d)
        y = np.array([a["a2"], a["p"], a["eta"], a["kappa"], a["mu"], a["eps"]])
        h = 1e-4 * d   # central difference of a power law: relative error ~h^2/d^2 = 1e-8
        dy = (np.array([ht.asymptotic(alpha, d + h)[k] for k in ("eta", "kappa", "mu", "eps")])
              - np.array([ht.asymptotic(alpha, d - h)[k] for k in ("eta", "kappa", "mu", "eps")])) / (2 * h)
        lhs = cf.zeta(alpha, d, y[0]) * d / 2 * dy
        g = ns.rhs_s(alpha, d, y)[2:]
        source = np.abs([0.5, 1 + 2 * y[0], y[0], d * y[1] / 2])   # inhomogeneous term of each equation
        assert np.all(np.abs(lhs - g) / source < 200 / d), (d, np.abs(lhs - g) / source * d)


def test_regular_solution_is_unphysical():
    """What the model predicts at Delta* -> infinity, the reason the table stops at d_far:
    a2 -> 16 (> 1: negative f0), negative viscosity, conductivity and mu*, zeta* > 0 again."""
    a = ht.asymptotic(0.7, 1e3)
    assert a["a2"] > 15 and a["eta"] < 0 and a["kappa"] < 0 and a["mu"] < 0 and a["zeta"] > 0


@pytest.mark.parametrize("alpha", (0.05, 0.3, 0.7, 0.8, 1.0))
def test_limits_are_the_sign_changes_in_order(alpha):
    lim = ht.limits(alpha)
    a2 = lambda d: ht.slaved_state(alpha, d)[0]   # noqa: E731
    z = lambda d: cf.zeta(alpha, d, a2(d))   # noqa: E731
    lo, hi = 1 - 1e-9, 1 + 1e-9   # Brent's tolerance is 1e-13: the sign must differ just either side
    assert -z(lo * lim.d_scale_separation) / cf.collision_rate(a2(lo * lim.d_scale_separation)) < 1
    assert -z(hi * lim.d_scale_separation) / cf.collision_rate(a2(hi * lim.d_scale_separation)) > 1
    assert a2(lo * lim.d_positive) < 1 < a2(hi * lim.d_positive)
    assert min(ht.damping_rates(alpha, lo * lim.d_antidamped)) > 0 > min(ht.damping_rates(alpha, hi * lim.d_antidamped))
    # breakdown order: hydrodynamics ends first, then positivity of f0, then the attractor
    assert 0.5 < lim.d_scale_separation < lim.d_positive < 2.5 < 4 < lim.d_antidamped < lim.d_second_zero
    if alpha > 0.05:
        assert z(lim.d_second_zero * lo) < 0 < z(lim.d_second_zero * hi)


def test_eta_antidamping_matches_the_documented_value():
    """docs/theory.md (measured independently when the d_far convention was chosen): at
    alpha = 0.8 the eta* rate turns negative near Delta* = 4.4 (first of the three, so it sets
    the limit), the kappa* rate near 5.5 with p = 0 (the far-start convention)."""
    d = ht.limits(0.8).d_antidamped
    assert d == pytest.approx(4.4, abs=0.05)
    assert ht.damping_rates(0.8, d)[0] == pytest.approx(0.0, abs=1e-9)
    rate_kappa_p0 = lambda d: (cf.nu_kappa(0.8, d, cf.a2_quasi_steady(0.8, d))   # noqa: E731
                               + d * cf.zeta_d(0.8, d, cf.a2_quasi_steady(0.8, d)) / 2
                               - 2 * cf.zeta(0.8, d, cf.a2_quasi_steady(0.8, d)))
    assert rate_kappa_p0(5.4) > 0 > rate_kappa_p0(5.6)


def test_table_extends_to_large_d_far_and_refuses_beyond_the_antidamping_limit():
    with pytest.raises(ValueError, match=r"d_far = 5\.0 is outside the allowed range \(0, 4\.64"):
        TransportTable(0.7, delta_range=(0.0, 5.0), d_far=5.0)
    far = TransportTable(0.7, delta_range=(0.0, 4.5), d_far=4.5)
    near = TransportTable(0.7)
    c = far(np.array([0.23, 1.0, 4.4]))
    assert np.all(c.eta > 0) and np.all(c.kappa > 0)
    assert max(far.interpolation_error.values()) < 1e-8   # the table's accuracy target (issue 2)
    # near Delta*_st = 0.2272 the start is forgotten: the d_far = 2 and 4.5 tables agree to
    # 1e-7 relative at Delta* = 0.23 (measured 9e-8 for mu*, the slowest-damped field)
    c2 = near(0.23)
    for f in ("a2", "eta", "kappa", "mu"):
        assert getattr(c, f)[0] == pytest.approx(getattr(c2, f), rel=2e-7, abs=1e-10)
    with pytest.raises(ValueError, match="above this table's range"):
        far(4.6)
