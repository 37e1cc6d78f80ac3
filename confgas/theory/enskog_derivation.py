"""Symbolic derivation of the Enskog collision integrals of the Delta model (docs/enskog.md#derivation).

Every collisional quantity of the Enskog theory at Navier–Stokes order is an average over colliding
pairs,

    < phi > = int dV1 dV2 f(V1) f(V2) int dn^ Theta(-g_n) |g_n| phi(V1, V2, n^),     g_n = (V1 - V2) . n^,

with one-particle weights ``f = f_M w`` (``f_M = exp(-V^2)/pi``: thermal speed v0 = 1, T = 1/2, m = 1)
and ``phi`` a polynomial in the velocities, ``n^`` and the post-collision velocities of the Delta rule
(docs/theory.md#the-delta-model).  In centre-of-mass and relative velocities, ``V1,2 = G +- g/2``, the
Gaussian factorises, ``g`` is written in polar form about ``n^`` and every monomial integrates in closed
form; the results are polynomials in alpha, Delta*, a2 and p = da2/dDelta* with coefficients in
Q[sqrt(2/pi), 1/pi].  Products are kept to linear order in (a2, p), the first Sonine approximation.

Sympy is a dependency of py-pde, so this module always imports; it is the derivation behind the closed
forms of :mod:`confgas.theory.enskog`, which the tests check against it (``derive()``), and is not used at
run time.
"""

from functools import lru_cache

import sympy as sp

ALPHA, DELTA, A2, P = sp.symbols("alpha Delta a2 p", real=True)
_GENS = ("Gx", "Gy", "g", "ct", "st", "cp", "sp", "alpha", "Delta", "a2", "p")
RING, *_X = sp.ring(",".join(_GENS), sp.QQ)
Gx, Gy, g, ct, st, cp, sn, alpha, delta, a2, p = _X
SMALL = (9, 10)   # generator indices of a2 and p: keep total degree <= 1 in them

# n^ = (ct, st); g at angle psi from n^: g = g (cos(theta + psi), sin(theta + psi)), psi in (pi/2, 3pi/2)
g_vec = (g * (ct * cp - st * sn), g * (st * cp + ct * sn))
abs_gn = -g * cp
V1 = (Gx + g_vec[0] / 2, Gy + g_vec[1] / 2)
V2 = (Gx - g_vec[0] / 2, Gy - g_vec[1] / 2)
N_HAT = (ct, st)
G_N = Gx * ct + Gy * st
KICK = (1 + alpha) / 2 * abs_gn + delta          # impulse on disk 1 along n^ (m = 1)
V1_POST = (V1[0] + KICK * ct, V1[1] + KICK * st)
V2_POST = (V2[0] - KICK * ct, V2[1] - KICK * st)


def sq(v):
    return v[0] ** 2 + v[1] ** 2


def sonine2(x):
    """S2(x) = x^2/2 - 2x + 1 (x = c^2 = V^2 at v0 = 1)."""
    return x ** 2 / 2 - 2 * x + 1


def truncate(poly):
    """Drop the terms of degree > 1 in (a2, p)."""
    return RING({m: c for m, c in poly.items() if m[SMALL[0]] + m[SMALL[1]] <= 1})


# --- one-particle weights w = f/f_M at T = 1/2 -------------------------------------------------
def f0(v):
    """The homogeneous distribution: 1 + a2 S2(V^2)."""
    return 1 + a2 * sonine2(sq(v))


def d_velocity(v, i):
    """(d f0/dV_i)/f_M."""
    return -2 * v[i] * f0(v) + 2 * a2 * v[i] * (sq(v) - 2)


def d_normal(v):
    """(n^ . d f0/dV)/f_M."""
    return N_HAT[0] * d_velocity(v, 0) + N_HAT[1] * d_velocity(v, 1)


def d_temperature(v):
    """(d f0/dT)/f_M at fixed n, with a2 following Delta* ∝ T^(-1/2): da2/dT = -p Delta* (T = 1/2)."""
    x = sq(v)
    return -2 * f0(v) + 2 * x * f0(v) - 2 * x * a2 * (x - 2) - p * delta * sonine2(x)


def heat_vector(v):
    """x-component of S(V) = V (V^2/2 - (d + 2) T/2) at T = 1/2."""
    return v[0] * (sq(v) / 2 - 1)


# --- the integral ---------------------------------------------------------------------------
def _beta(a, b):
    return sp.gamma(sp.Rational(a + 1, 2)) * sp.gamma(sp.Rational(b + 1, 2)) / sp.gamma(sp.Rational(a + b + 2, 2))


@lru_cache(None)
def _full(a, b):     # int_0^2pi cos^a sin^b
    return sp.Integer(0) if a % 2 or b % 2 else 2 * _beta(a, b)


@lru_cache(None)
def _half(a, b):     # int_{pi/2}^{3pi/2} cos^a sin^b  (psi = pi + psi', |psi'| < pi/2)
    return sp.Integer(0) if b % 2 else (-1) ** a * _beta(a, b)


@lru_cache(None)
def _gauss(a):       # <G_x^a> for exp(-2 G^2): variance 1/4
    return sp.Integer(0) if a % 2 else sp.factorial2(a - 1) * sp.Rational(1, 4) ** (a // 2)


@lru_cache(None)
def _radial(k):      # int_0^inf g^(k+1) exp(-g^2/2) dg / (2 pi)
    return 2 ** sp.Rational(k, 2) * sp.gamma(sp.Rational(k + 2, 2)) / (2 * sp.pi)


def average(phi, w1=None, w2=None):
    """< Theta(-g_n) |g_n| phi > with weights ``w1``, ``w2`` (ring elements; default :func:`f0`),
    as a sympy expression in ALPHA, DELTA, A2, P, linear in (A2, P)."""
    w1 = f0(V1) if w1 is None else w1
    w2 = f0(V2) if w2 is None else w2
    integrand = truncate(truncate(truncate(abs_gn * phi) * w1) * w2)
    moments = {}
    for (ex, ey, eg, ec, es, ecp, esp, ea, ed, e2, ep), c in integrand.items():
        if ex % 2 or ey % 2 or esp % 2 or (ec + es) % 2:
            continue
        m = _gauss(ex) * _gauss(ey) * _radial(eg) * _full(ec, es) * _half(ecp, esp)
        key = (ea, ed, e2, ep)
        moments[key] = moments.get(key, 0) + sp.Rational(c.numerator, c.denominator) * m
    return sp.expand(sum(sp.nsimplify(v) * ALPHA ** ea * DELTA ** ed * A2 ** e2 * P ** ep
                         for (ea, ed, e2, ep), v in moments.items()))


def derive() -> dict:
    """The reduced Enskog integrals of docs/enskog.md#collisional-integrals, keyed like the functions of
    :mod:`confgas.theory.enskog` (each without its phi chi or phi^2 chi factor)."""
    pi = sp.pi
    psi_xy = lambda v: v[0] * v[1]   # noqa: E731
    energy = (sq(V1_POST) + sq(V2_POST) - sq(V1) - sq(V2)) / 2
    shear1, shear2 = -N_HAT[1] * d_velocity(V1, 0), -N_HAT[1] * d_velocity(V2, 0)
    t1, t2 = d_temperature(V1), d_temperature(V2)
    return {
        "collision_rate": average(RING(1)),
        "zeta": -average(energy),
        "pressure": 2 / pi * average(KICK),
        "eta_source": 8 / pi * average(psi_xy(V1_POST) - psi_xy(V1), f0(V1), shear2),
        "eta_transfer": 8 / pi * (average(KICK * ct * st * psi_xy(V2), f0(V1), RING(1))
                                  + average(KICK * ct * st * psi_xy(V1), RING(1), f0(V2))),
        "bulk_viscosity": -1 / pi**2 * (average(KICK, -d_normal(V1), f0(V2)) - average(KICK, f0(V1), -d_normal(V2))),
        "eta_gradient": -4 / pi**2 * (average(KICK * ct * st, shear1, f0(V2))
                                      - average(KICK * ct * st, f0(V1), shear2)),
        "zeta_u": -2 / pi * average(energy, f0(V1), d_normal(V2)),
        "kappa_source": -4 / pi * average((heat_vector(V1_POST) - heat_vector(V1)) * ct, f0(V1), t2),
        "mu_source": -8 / pi * average((heat_vector(V1_POST) - heat_vector(V1)) * ct),
        "kappa_gradient": -4 / pi**2 * (average(KICK * G_N * ct**2, t1, f0(V2))
                                        - average(KICK * G_N * ct**2, f0(V1), t2)),
        "kappa_transfer": 8 / pi * (average(KICK * G_N * ct * heat_vector(V2), f0(V1), RING(1))
                                    + average(KICK * G_N * ct * heat_vector(V1), RING(1), f0(V2))),
    }
