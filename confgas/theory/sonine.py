"""Homogeneous state beyond the first Sonine approximation: the moment hierarchy closed at a_K.

The scaled distribution is truncated after the K-th Sonine (Laguerre) polynomial of ``x = c^2``,

    F(c) = phi(c) [1 + sum_{k=2..K} a_k L_k(c^2)],        a_k = <L_k(c^2)>       (d = 2),

(K = 2 is the seed's first Sonine approximation, K = 3 adds ``a3``).  The moments
``m_j = <x^j>`` obey ``dm_j/ds = -mu_j + j zeta* m_j`` with the collisional moments
``mu_j = -int x^j J*[F, F] dc`` and ``zeta* = mu_1`` (docs/theory.md#homogeneous-state,
docs/theory.md#sonine-coefficient-a2); inverting ``m(a)`` gives
``da/ds = F(Delta*, a)``.  The ``mu_j`` are quadratic in ``a``; their coefficients are exact
quadratures (:mod:`confgas.theory.collision_integrals`).  ``linear=True`` (the default) drops
every product of two Sonine coefficients (in ``mu_j`` and in ``zeta* m_j``), the seed's
linearisation: K = 2 then reproduces (ap.5) and (ap.9) exactly.  ``linear=False`` keeps them.

:func:`steady_state` solves ``zeta* = 0, F = 0`` (the steady state of docs/theory.md#homogeneous-state);
:func:`hcs` the homogeneous cooling state (Delta* = 0); :func:`normal_solution` a(Delta*) on
either branch (the same convention as docs/theory.md#normal-solutions).
"""

import math
from dataclasses import dataclass
from functools import cache

import numpy as np
from numpy.polynomial import laguerre
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, fsolve

from ..params import check_alpha, check_int, check_range
from . import closed_forms as cf
from . import collision_integrals as ci
from .normal_solutions import D_FAR

K_MAX = 5
K_DEFAULT = 3   # a2 and a3 (issue 12); K = 4, 5 show the convergence of the expansion


def laguerre_coef(k):
    """Coefficients (lowest first) of the Laguerre polynomial L_k(x), the d = 2 Sonine polynomial."""
    return laguerre.lag2poly(np.eye(k + 1)[k])


def _power(j):
    return np.eye(j + 1)[j]


@cache
def _moment_polynomials(j, K):
    """C[i, k] (polynomials in (beta, Delta*)) with ``int x^j J*[phi h_i, phi h_k] = sum a_i a_k C[i, k]``,
    h_0 = 1, h_i = L_{i+1} (i = 1..K-1)."""
    polys = [np.array([1.0])] + [laguerre_coef(k) for k in range(2, K + 1)]
    n = 3 * K + 1   # exact: degree <= 6K in each velocity component, 8K in g_n (see collision_integrals)
    pairs = [(hi, hk) for hi in polys for hk in polys]
    coef = ci.collision_moments(
        lambda cx, cy: [ci.radial(_power(j), cx * cx + cy * cy)],
        [lambda x1, y1, x2, y2, hi=hi, hk=hk: [ci.radial(hi, x1 * x1 + y1 * y1) * ci.radial(hk, x2 * x2 + y2 * y2)]
         for hi, hk in pairs], n)
    out = np.empty((K, K), dtype=object)
    for idx, c in enumerate(coef):
        out[divmod(idx, K)] = c
    return out


@cache
def _moment_map(K):
    """m_j = m0_j + R[j] . a for j = 0..K: m0_j = j!, R[j, k-2] = int phi x^j L_k (exact quadrature)."""
    m0 = np.array([math.factorial(j) for j in range(K + 1)], dtype=float)
    R = np.array([[ci.one_particle(lambda cx, cy, j=j, k=k: ci.radial(np.polynomial.polynomial.polymul(
        _power(j), laguerre_coef(k)), cx * cx + cy * cy)) for k in range(2, K + 1)] for j in range(K + 1)])
    return m0, R


def check_order(K):
    """Number of Sonine coefficients kept: K in [2, K_MAX] (a_2 ... a_K)."""
    return check_int("K (highest Sonine order)", K, 2, K_MAX)


def collisional_moments(alpha, d, a, linear=True):
    """mu_j = -int x^j J*[F, F] dc for j = 1..K (``a = (a_2..a_K)``); ``mu_1 = zeta*``."""
    K = len(a) + 1
    av = np.concatenate([[1.0], a])
    out = np.empty(K)
    for j in range(1, K + 1):
        C = _moment_polynomials(j, K)
        s = 0.0
        for i in range(K):
            for k in range(K):
                if linear and i and k:
                    continue
                s += av[i] * av[k] * ci.evaluate(C[i, k], alpha, d)
        out[j - 1] = -s
    return out


def cooling_rate(alpha, d, a, linear=True):
    """zeta*(Delta*, a_2..a_K) (ap.5 generalised)."""
    return float(collisional_moments(alpha, d, a, linear)[0])


def sonine_rates(alpha, d, a, linear=True):
    """F(Delta*, a) = da/ds for a = (a_2..a_K)."""
    a = np.asarray(a, dtype=float)
    K = len(a) + 1
    mu = collisional_moments(alpha, d, a, linear)
    m0, R = _moment_map(K)
    j = np.arange(K + 1)
    if linear:
        # zeta* m_j to linear order: zeta0 m0_j + (zeta0 R_j + m0_j zeta_a) . a
        z0 = collisional_moments(alpha, d, np.zeros_like(a), True)[0]
        za = mu[0] - z0
        zm = z0 * (m0 + R @ a) + m0 * za
    else:
        zm = mu[0] * (m0 + R @ a)
    dm = -np.concatenate([[0.0], mu]) + j * zm
    return np.linalg.solve(R[2:], dm[2:])


@dataclass(frozen=True)
class SonineState:
    """Homogeneous state at ``delta_star``: Sonine coefficients a_2..a_K and zeta*."""

    alpha: float
    delta_star: float
    a: np.ndarray
    zeta: float

    @property
    def a2(self):
        return float(self.a[0])

    @property
    def a3(self):
        return float(self.a[1]) if len(self.a) > 1 else 0.0


def _solve_a(alpha, d, K, linear, guess):
    """Root of F(Delta*, a) = 0 in a (the quasi-steady a at fixed Delta*)."""
    a, info, _, msg = fsolve(lambda a: sonine_rates(alpha, d, a, linear), guess, xtol=1e-12, full_output=True)
    if not np.all(np.abs(info["fvec"]) < 1e-12):   # F is O(1): 1e-12 is a converged root
        raise RuntimeError(f"Sonine coefficients at alpha={alpha}, Delta*={d}: {msg}")
    return a


def _first_guess(alpha, d, K):
    g = np.zeros(K - 1)
    g[0] = cf.a2_quasi_steady(alpha, d)
    return g


def hcs(alpha, K=K_DEFAULT, linear=True) -> SonineState:
    """Homogeneous cooling state (Delta* = 0): F(0, a) = 0."""
    alpha, K = check_alpha(alpha), check_order(K)
    a = _solve_a(alpha, 0.0, K, linear, _first_guess(alpha, 0.0, K))
    return SonineState(alpha, 0.0, a, cooling_rate(alpha, 0.0, a, linear))


def steady_state(alpha, K=K_DEFAULT, linear=True) -> SonineState:
    """Steady state: zeta*(Delta*, a) = 0 with a the root of F = 0 (docs/theory.md#homogeneous-state generalised)."""
    alpha, K = check_alpha(alpha), check_order(K)
    if alpha == 1.0:
        return SonineState(alpha, 0.0, np.zeros(K - 1), 0.0)
    guess = [_first_guess(alpha, cf.delta_st_gaussian(alpha), K)]

    def zeta_at(d):
        guess[0] = _solve_a(alpha, d, K, linear, guess[0])
        return cooling_rate(alpha, d, guess[0], linear)

    d_g = cf.delta_st_gaussian(alpha)
    d = brentq(zeta_at, 0.8 * d_g, 1.2 * d_g, xtol=1e-15, rtol=1e-14)
    a = _solve_a(alpha, d, K, linear, guess[0])
    return SonineState(alpha, float(d), a, cooling_rate(alpha, d, a, linear))


def normal_solution(alpha, delta_star, K=K_DEFAULT, linear=True, d_far=D_FAR, rtol=1e-10):
    """a_2..a_K on the normal solution at the Delta* values ``delta_star`` (one branch at a time:
    all below or all above Delta*_st), shape (len, K-1).

    Cooling branch: integrated in s (dDelta*/ds = zeta* Delta*/2) from the HCS, started at
    Delta* = 1e-8 (the error decays like a negative power of Delta*, docs/theory.md#normal-solutions); heating branch:
    from the quasi-steady a at ``d_far`` (docs/theory.md#normal-solutions convention).  Both use ln Delta* as the
    independent variable, so the steady point itself is reached only asymptotically: values
    within 1e-6 relative of Delta*_st are returned as the steady ones.
    """
    alpha, K = check_alpha(alpha), check_order(K)
    d = np.atleast_1d(np.asarray(check_range("delta_star", delta_star, 0.0, d_far, lo_open=True), dtype=float))
    st = steady_state(alpha, K, linear)
    near = np.abs(d - st.delta_star) <= 1e-6 * max(st.delta_star, 1e-300)
    out = np.tile(st.a, (d.size, 1))
    far = d[~near]
    if far.size == 0:
        return out
    cooling = far < st.delta_star
    if cooling.any() and not cooling.all():
        raise ValueError("delta_star must lie on one branch (all below or all above Delta*_st)")
    if cooling.all():
        d0, a0 = 1e-8, hcs(alpha, K, linear).a
    else:
        d0 = d_far
        a0 = _solve_a(alpha, d_far, K, linear, _first_guess(alpha, d_far, K))

    def rhs(lnd, a):
        z = cooling_rate(alpha, math.exp(lnd), a, linear)
        return sonine_rates(alpha, math.exp(lnd), a, linear) / (z / 2)

    order = np.argsort(far) if cooling.all() else np.argsort(-far)
    targets = np.log(far[order])
    sol = solve_ivp(rhs, (math.log(d0), targets[-1]), a0, t_eval=targets, method="LSODA", rtol=rtol,
                    atol=rtol * 1e-3)
    if not sol.success:
        raise RuntimeError(f"Sonine normal solution at alpha={alpha}: {sol.message}")
    res = np.empty((far.size, K - 1))
    res[order] = sol.y.T
    out[~near] = res
    return out
