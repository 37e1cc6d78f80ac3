"""Closed-form kinetic-theory functions of the Delta model (first Sonine approximation).

Every function is plain arithmetic in ``(alpha, d, a2[, p])`` with ``d = Delta*``: it works
elementwise on numpy arrays, on Python floats, and inside Numba kernels (each is ``register_jitable``:
callable from any kernel).
Equation references: seed appendix ``(ap.n)`` and the sections of ``docs/theory.md``.
"""

import math

from numba.extending import register_jitable

SQRT_2PI = math.sqrt(2.0 * math.pi)
SQRT_PI_2 = math.sqrt(math.pi / 2.0)


# --- cooling rate and its partial derivatives (ap.5) with the corrected prefactor, docs/theory.md#homogeneous-state
@register_jitable
def zeta(alpha, d, a2):
    """Reduced cooling rate zeta*(alpha, Delta*, a2), (ap.5) with prefactor sqrt(2 pi)."""
    return SQRT_2PI * ((1 - alpha**2) / 2 * (1 + 3 * a2 / 16) - SQRT_PI_2 * alpha * d - (1 - a2 / 16) * d**2)


@register_jitable
def zeta_d(alpha, d, a2):
    """Partial derivative of zeta* with respect to Delta* at fixed a2 (docs/theory.md#sonine-coefficient-a2)."""
    return -SQRT_2PI * (SQRT_PI_2 * alpha + 2 * (1 - a2 / 16) * d)


@register_jitable
def zeta_a(alpha, d):
    """Partial derivative of zeta* with respect to a2 (docs/theory.md#sonine-coefficient-a2); also Z at a2 = 0."""
    return SQRT_2PI * (3 * (1 - alpha**2) / 32 + d**2 / 16)


# --- Sonine coefficient equation (ap.9)-(ap.13), docs/theory.md#sonine-coefficient-a2
@register_jitable
def a0(alpha, d):
    """(ap.10)."""
    return 4 * ((1 - alpha**2) / 2 - SQRT_PI_2 * alpha * d - d**2)


@register_jitable
def a1(alpha, d):
    """(ap.11)."""
    return ((3 * (1 - alpha**2)) / 2 + d**2) / 4


@register_jitable
def b0(alpha, d):
    """(ap.12), expanded."""
    return (-7 + 5 * alpha**2 + 2 * alpha**4 + (10 + 12 * alpha**2) * d**2 + 4 * d**4
            + SQRT_2PI * alpha * (5 + 3 * alpha**2 + 4 * d**2) * d)


@register_jitable
def b1(alpha, d):
    """(ap.13), expanded."""
    return (SQRT_PI_2 * (3 * alpha**3 + 11 * alpha - 2) * d
            - (209 + 32 * alpha - 147 * alpha**2 - 30 * alpha**4 - (78 + 36 * alpha**2) * d**2 + 4 * d**4) / 16)


@register_jitable
def sonine_rate(alpha, d, a2):
    """F = da2/ds, (ap.9) without the misprinted 1/Delta* (docs/corrections.md item 2)."""
    return SQRT_2PI / 8 * (b0(alpha, d) + 4 * a0(alpha, d) + (b1(alpha, d) + 4 * (a1(alpha, d) + a0(alpha, d))) * a2)


@register_jitable
def sonine_rate_a(alpha, d):
    """F_a = dF/da2 (< 0: a2 relaxes on the collision time scale)."""
    return SQRT_2PI / 8 * (b1(alpha, d) + 4 * (a1(alpha, d) + a0(alpha, d)))


@register_jitable
def sonine_rate_d(alpha, d, a2):
    """F_D = dF/dDelta* at fixed a2."""
    db0 = 2 * (10 + 12 * alpha**2) * d + 16 * d**3 + SQRT_2PI * alpha * (5 + 3 * alpha**2 + 12 * d**2)
    db1 = SQRT_PI_2 * (3 * alpha**3 + 11 * alpha - 2) + ((78 + 36 * alpha**2) * 2 * d - 16 * d**3) / 16
    da0 = -4 * (SQRT_PI_2 * alpha + 2 * d)
    da1 = d / 2
    return SQRT_2PI / 8 * (db0 + 4 * da0 + (db1 + 4 * (da1 + da0)) * a2)


@register_jitable
def a2_quasi_steady(alpha, d):
    """Root of F(alpha, d, a2) = 0 in a2 (F is linear in a2)."""
    return -(b0(alpha, d) + 4 * a0(alpha, d)) / (b1(alpha, d) + 4 * (a1(alpha, d) + a0(alpha, d)))


@register_jitable
def a2_hcs(alpha):
    """Sonine coefficient of the homogeneous cooling state (Delta* = 0), docs/theory.md#sonine-coefficient-a2."""
    return 16 * (1 - alpha) * (1 - 2 * alpha**2) / (57 - 25 * alpha + 30 * alpha**2 * (1 - alpha))


@register_jitable
def delta_st_gaussian(alpha):
    """Steady Delta* with a2 = 0: root of zeta*(alpha, d, 0) = 0, docs/theory.md#homogeneous-state."""
    return (-SQRT_PI_2 * alpha + (math.pi * alpha**2 / 2 + 2 * (1 - alpha**2)) ** 0.5) / 2


# --- collision frequencies, docs/theory.md#collision-frequencies [derived]
@register_jitable
def nu_eta(alpha, d, a2):
    """Shear-viscosity collision frequency nu_eta*."""
    return SQRT_2PI / 8 * ((7 - 3 * alpha) * (1 + alpha) * (1 - a2 / 32)
                           + 4 * SQRT_PI_2 * (1 - alpha) * d - 2 * d**2 * (1 + 3 * a2 / 32))


@register_jitable
def nu_kappa(alpha, d, a2):
    """Heat-conductivity collision frequency nu_kappa* (= nu_mu* at low density)."""
    return SQRT_2PI / 16 * ((1 + alpha) * (19 - 15 * alpha) - 4 * SQRT_PI_2 * (5 * alpha - 1) * d - 10 * d**2
                            + a2 / 32 * ((1 + alpha) * (7 - 3 * alpha) + 6 * d**2))


nu_mu = nu_kappa


# --- Euler coefficient zeta_1, docs/theory.md#euler-coefficient-zeta1
@register_jitable
def z_coef(alpha, d, a2):
    """Z = int c^2 L*(phi_M S2); zeta_1 = Z * eps."""
    return SQRT_2PI / 1024 * (96 * (1 - alpha**2) + 64 * d**2 + a2 * (9 * (1 - alpha**2) + 30 * d**2))


@register_jitable
def lam_coef(alpha, d, a2):
    """Lambda = int c^4 L*(phi_M S2) (= -chi of (ap.17) with its misprints fixed)."""
    return ((SQRT_2PI * (209 + 32 * alpha - 147 * alpha**2 - 30 * alpha**4 - (78 + 36 * alpha**2) * d**2 + 4 * d**4)
             - 16 * math.pi * d * (3 * alpha**3 + 11 * alpha - 2)) / 64
            + SQRT_2PI / 2048 * a2 * (103 + 64 * alpha - 69 * alpha**2 + 30 * alpha**4
                                      + (198 - 108 * alpha**2) * d**2 + 60 * d**4))


# --- quantities along the normal solution (p = da2/dDelta*) ----------------------------------
@register_jitable
def dzeta_total(alpha, d, a2, p):
    """Total derivative d zeta*/d Delta* along the normal solution, zeta_D + zeta_a p."""
    return zeta_d(alpha, d, a2) + zeta_a(alpha, d) * p


@register_jitable
def psi(alpha, d, a2, p):
    """psi = zeta*/2 - (Delta*/2) d zeta*/d Delta*, (2.25)."""
    return SQRT_PI_2 * ((1 - alpha**2) / 2 * (1 + 3 * a2 / 16) + (1 - a2 / 16) * d**2
                        - (3 * (1 - alpha**2) / 32 + d**2 / 16) * d * p)


@register_jitable
def collision_rate(a2):
    """Collisions per particle per unit s, d tau/ds = sqrt(2 pi)(1 - a2/16), docs/theory.md#homogeneous-state."""
    return SQRT_2PI * (1 - a2 / 16)
