"""The heating branch far out: its Delta* -> infinity behaviour and where it stops meaning anything.

On the heating branch the first-Sonine normal solutions are started at ``d_far`` (docs/theory.md#normal-solutions,
docs/theory.md#heating-branch-and-the-d_far-convention).  This module says what lies beyond.

Large-Delta* expansion of the closed forms along ``F = 0`` (a2 slaved to Delta*: its relaxation
rate -F_a grows like Delta*^4, the drift of Delta* like Delta*^2), with ``u = 1/Delta*``,
``D = Delta*`` (derived with sympy from :mod:`.closed_forms`; :func:`asymptotic`)::

    a2     = 16 + 16 sqrt(2 pi) alpha u + 96 (2 alpha^2 - 7) u^2 + O(u^3)
    p      = da2/dD = -16 sqrt(2 pi) alpha u^2 + 192 (7 - 2 alpha^2) u^3 + O(u^4)
    zeta*  = pi alpha D + 10 sqrt(2 pi)(alpha^2 - 4) + O(u)
    r_eta  = nu_eta* - zeta*/2                          = -(5 sqrt(2 pi)/8) D^2  + (pi/4)(2 - 7 alpha) D + O(1)
    r_kap  = nu_kappa* + (D/2) dzeta*/dD - 2 zeta*      = -(7 sqrt(2 pi)/16) D^2 + (pi/8)(2 - 19 alpha) D + O(1)
    r_mu   = nu_mu* - 3 zeta*/2                         = r_kap + O(1)
    c_eps  = (3 zeta* - Lam + 4 Z (1 + a2) - Z D p)/2  = -(17 sqrt(2 pi)/64) D^4 + O(D^3)

so the solution of the transport equations regular at Delta* -> infinity is, to leading order,
the algebraic fixed point (its d/ds correction is O(u) relative)::

    eta*  = 1/(2 r_eta)  ~ -4/(5 sqrt(2 pi) D^2)       kappa* = 33/r_kap ~ -528/(7 sqrt(2 pi) D^2)
    mu*   = 16/r_mu     ~ -256/(7 sqrt(2 pi) D^2)      eps    = (D p/2)/c_eps ~ (512/17) alpha/D^5

That is the model's answer and it is unphysical on every count: ``a2 -> 16`` (the first-Sonine
f0 = phi_M (1 + a2 S2) is negative at c^2 = 2 as soon as a2 > 1), zeta* turns positive again
(a spurious second zero of zeta*, :attr:`Limits.d_second_zero`), and the eta*, kappa*, mu*
equations are anti-damped (negative viscosity and conductivity), so no pull-back solution from
infinity exists.  The physical reason: at Delta* >~ 1 the Delta injection heats a gas by a large
factor within one collision time (-zeta* = 4 per collision at Delta* = 1, alpha = 0.7), so there
is no local equilibrium and no hydrodynamics.  :func:`limits` gives the Delta* of each breakdown;
``d_far`` must stay below the anti-damping limit.
"""

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from . import closed_forms as cf

SQRT_2PI = cf.SQRT_2PI
D_SCAN_MAX = 200.0   # the breakdowns below all lie at Delta* < 60 for 0 < alpha <= 1


def asymptotic(alpha, d):
    """Leading large-Delta* behaviour (module docstring) of the heating branch at ``d``: dict of
    a2, p, zeta, the damping rates r_eta, r_kappa, r_mu, c_eps, and the regular solution eta,
    kappa, mu, eps (each with relative error O(1/Delta*))."""
    u = 1.0 / np.asarray(d, dtype=float)
    a2 = 16 + 16 * SQRT_2PI * alpha * u + 96 * (2 * alpha**2 - 7) * u**2
    p = -16 * SQRT_2PI * alpha * u**2 + 192 * (7 - 2 * alpha**2) * u**3
    zeta = math.pi * alpha / u + 10 * SQRT_2PI * (alpha**2 - 4)
    r_eta = -5 * SQRT_2PI / 8 / u**2 + math.pi / 4 * (2 - 7 * alpha) / u
    r_kappa = -7 * SQRT_2PI / 16 / u**2 + math.pi / 8 * (2 - 19 * alpha) / u
    c_eps = -17 * SQRT_2PI / 64 / u**4
    return dict(a2=a2, p=p, zeta=zeta, r_eta=r_eta, r_kappa=r_kappa, r_mu=r_kappa, c_eps=c_eps,
                eta=1 / (2 * r_eta), kappa=33 / r_kappa, mu=16 / r_kappa, eps=-8 * SQRT_2PI * alpha * u / c_eps)


def slaved_state(alpha, d):
    """(a2, p) on F = 0 at Delta* = ``d``: a2 = a2_quasi_steady, p its exact derivative."""
    num = cf.b0(alpha, d) + 4 * cf.a0(alpha, d)
    den = cf.b1(alpha, d) + 4 * (cf.a1(alpha, d) + cf.a0(alpha, d))
    h = 1e-6 * np.maximum(1.0, np.abs(d))   # central difference of a rational function: error ~1e-12 relative
    p = (cf.a2_quasi_steady(alpha, d + h) - cf.a2_quasi_steady(alpha, d - h)) / (2 * h)
    return -num / den, p


def damping_rates(alpha, d):
    """(r_eta, r_kappa, r_mu): damping rates of the eta*, kappa*, mu* equations (docs/theory.md#transport-equations)
    along
    F = 0; the normal solutions are attracting (a pull-back start is forgotten) where all are > 0."""
    a2, p = slaved_state(alpha, d)
    z = cf.zeta(alpha, d, a2)
    return (cf.nu_eta(alpha, d, a2) - z / 2,
            cf.nu_kappa(alpha, d, a2) + d * cf.dzeta_total(alpha, d, a2, p) / 2 - 2 * z,
            cf.nu_mu(alpha, d, a2) - 1.5 * z)


@dataclass(frozen=True)
class Limits:
    """Where the first-Sonine heating branch breaks down (Delta* values, along F = 0).

    ``d_scale_separation``: the Delta injection heats the gas by a factor e per collision,
    -zeta*/(dtau/ds) = 1 (no local equilibrium beyond: hydrodynamics ends here);
    ``d_positive``: a2 = 1, beyond which f0 = phi_M (1 + a2 S2) < 0 at c^2 = 2;
    ``d_antidamped``: first sign change of a damping rate of eta*, kappa*, mu* (the largest
    allowed ``d_far``: beyond it a pull-back start is amplified, not forgotten);
    ``d_second_zero``: zeta* = 0 again (a spurious second steady state of the model).
    """

    alpha: float
    d_scale_separation: float
    d_positive: float
    d_antidamped: float
    d_second_zero: float


def _first_root(f, lo, hi=D_SCAN_MAX, n=4000):
    """Smallest root of ``f`` (vectorised) on (lo, hi], bracketed on a geometric grid and
    refined by Brent."""
    x = np.geomspace(lo, hi, n)
    v = f(x)
    i = np.flatnonzero(np.sign(v[1:]) != np.sign(v[:-1]))
    return math.inf if i.size == 0 else brentq(f, x[i[0]], x[i[0] + 1], xtol=1e-13, rtol=1e-13)


def limits(alpha, d_from=None) -> Limits:
    """The breakdown points (:class:`Limits`) of the heating branch of ``alpha``, searched above
    ``d_from`` (default: the Gaussian estimate of Delta*_st, or 1e-3 for elastic disks)."""
    lo = d_from or max(cf.delta_st_gaussian(alpha), 1e-3) * 1.01
    a2 = lambda d: slaved_state(alpha, d)[0]   # noqa: E731
    return Limits(
        alpha=float(alpha),
        d_scale_separation=_first_root(lambda d: -cf.zeta(alpha, d, a2(d)) / cf.collision_rate(a2(d)) - 1, lo),
        d_positive=_first_root(lambda d: a2(d) - 1, lo),
        d_antidamped=_first_root(lambda d: np.min(damping_rates(alpha, d), axis=0), lo),
        d_second_zero=_first_root(lambda d: cf.zeta(alpha, d, a2(d)), lo))
