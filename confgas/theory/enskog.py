"""Enskog theory of the Delta model at packing fraction phi (first Sonine; docs/enskog.md).

The dense gas differs from the dilute one (docs/theory.md) in two ways:

* collisions are ``chi(phi)`` times more frequent (the pair correlation at contact,
  :data:`CONTACT_VALUES`), so every collision frequency and the cooling rate carry a factor chi and the
  homogeneous state is the dilute one on a clock ``s_E = chi s`` (docs/enskog.md#homogeneous-state);
* momentum and energy are carried across the contact distance ``sigma`` in a collision (collisional
  transfer), which adds to the pressure, the viscosities, the heat flux and the cooling rate terms of
  order ``phi chi`` and ``phi^2 chi`` (docs/enskog.md#navier-stokes-coefficients).

The collisional integrals below are closed forms in ``(alpha, d = Delta*, a2[, p = da2/dDelta*])``, each
without its density factor; they come from :func:`confgas.theory.enskog_derivation.derive` (the tests
compare the two) and reduce at Delta* = 0 to Garzó & Dufty's inelastic hard disks (PRE 59, 5895 (1999)),
at alpha = 1 to Gass's elastic ones (J. Chem. Phys. 54, 1898 (1971)).  Units are the seed's: ``l = 1/(n
sigma)``, ``v0 = sqrt(2T/m)``; ``density`` is ``n sigma^2`` and ``phi = pi n sigma^2/4``.
"""

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numba.extending import register_jitable

from ..params import check_range
from . import closed_forms as cf
from . import normal_solutions as ns

R = math.sqrt(2.0 / math.pi)   # sqrt(2/pi), the Delta* terms' constant

# --- pair correlation at contact -----------------------------------------------------------------


@dataclass(frozen=True)
class ContactValue:
    """A closure chi(phi) for hard disks, its logarithmic derivative phi dln(chi)/dphi, and the largest local
    packing fraction ``phi_max`` where it is used (a PDE cell beyond it stops the run)."""

    name: str
    chi: Callable[[float], float]
    dlog: Callable[[float], float]
    note: str
    phi_max: float


def _henderson(phi):
    return (1 - 7 * phi / 16) / (1 - phi) ** 2


def _henderson_dlog(phi):
    return phi * (25 - 7 * phi) / (16 * (1 - phi) ** 3) / _henderson(phi)


PHI_FREEZE, PHI_RCP = 0.69, 0.82   # Torquato's freezing and random-close-packing fractions of hard disks


def _torquato(phi):
    phi = np.asarray(phi, dtype=float)
    dense = _henderson(PHI_FREEZE) * (PHI_RCP - PHI_FREEZE) / (PHI_RCP - np.minimum(phi, PHI_RCP - 1e-12))
    return np.where(phi <= PHI_FREEZE, _henderson(np.minimum(phi, PHI_FREEZE)), dense)[()]


def _torquato_dlog(phi):
    phi = np.asarray(phi, dtype=float)
    dense = phi / (PHI_RCP - np.minimum(phi, PHI_RCP - 1e-12))
    return np.where(phi <= PHI_FREEZE, _henderson_dlog(np.minimum(phi, PHI_FREEZE)), dense)[()]


CONTACT_VALUES = {
    "henderson": ContactValue(
        "henderson", _henderson, _henderson_dlog,
        "Henderson, Mol. Phys. 30, 971 (1975): chi = (1 - 7 phi/16)/(1 - phi)^2; its virial series has the exact "
        "second and, to 0.1 %, third coefficient of hard disks; within 1 % of simulated hard-disk pressures "
        "up to phi = 0.5 (docs/enskog.md#contact-value)", 0.5),
    "torquato": ContactValue(
        "torquato", _torquato, _torquato_dlog,
        "Torquato, PRE 51, 3170 (1995): Henderson's chi up to freezing (phi_f = 0.69), then chi(phi_f) (phi_c - "
        "phi_f)/(phi_c - phi), diverging at random close packing phi_c = 0.82: the pressure stops a cluster's "
        "collapse (docs/enskog.md#dense-clusters)", 0.81),
}
DEFAULT_CONTACT = "henderson"
PHI_MAX = 0.5   # the largest mean packing fraction of a table: beyond, the fluid nears freezing (phi ~ 0.70)


def packing_fraction(density) -> float:
    """phi = pi n sigma^2/4 of a reduced number density ``density = n sigma^2``, checked against
    :data:`PHI_MAX`."""
    check_range("density", density, 0.0, 4 * PHI_MAX / math.pi)
    return math.pi * float(density) / 4


@dataclass(frozen=True)
class DensityFactors:
    """The density factors of the Enskog coefficients at one packing fraction (docs/enskog.md#normal-solutions).

    ``chi`` the contact value, ``beta = phi dln(chi)/dphi``; ``c1 = phi chi`` multiplies the
    kinetic sources and transfer terms, ``c2 = phi^2 chi`` the gradient terms of the collisional fluxes,
    ``c_mu = phi chi (1 + beta/2)`` the density-gradient source of the heat flux.
    """

    density: float
    phi: float
    chi: float
    beta: float
    contact: str

    @property
    def c1(self) -> float:
        return self.phi * self.chi

    @property
    def c2(self) -> float:
        return self.phi**2 * self.chi

    @property
    def c_mu(self) -> float:
        return self.phi * self.chi * (1 + self.beta / 2)


def density_factors(density, contact=DEFAULT_CONTACT) -> DensityFactors:
    """:class:`DensityFactors` of ``density = n sigma^2`` with the closure ``contact`` (a key of
    :data:`CONTACT_VALUES`)."""
    if contact not in CONTACT_VALUES:
        raise ValueError(f"contact = {contact!r} is not a known closure; choose one of {sorted(CONTACT_VALUES)}")
    phi = packing_fraction(density)
    cv = CONTACT_VALUES[contact]
    return DensityFactors(float(density), phi, cv.chi(phi), cv.dlog(phi), contact)


# --- collisional integrals (docs/enskog.md#collisional-integrals), d = Delta* -------------------------
@register_jitable
def pressure(alpha, d, a2):
    """Collisional pressure, p* = p/(n T) = 1 + phi chi pressure(...)."""
    return (1 + alpha) + 2 * R * d * (1 - a2 / 16)


@register_jitable
def pressure_d(alpha, d, a2, p):
    """Total derivative of :func:`pressure` along the normal solution (da2/dDelta* = p)."""
    return 2 * R * (1 - a2 / 16 - d * p / 16)


def structure_factor_zero(density, contact=DEFAULT_CONTACT):
    """S(k -> 0) = 1/(d(beta p)/dn) of elastic hard disks at ``density`` (the compressibility of the
    closure's equation of state; 0.853 at n = 0.05 with Henderson's chi)."""
    f = density_factors(density, contact)
    return 1 / combine(pieces(1.0, 0.0, np.zeros(ns.N_FIELDS + N_EXTRA)), f.chi, f.beta, f.phi)[7]


@register_jitable
def eta_source(alpha, d, a2):
    """Collisional source of the kinetic shear viscosity: its equation has 1/2 (1 + phi chi eta_source)."""
    return (1 + alpha) * (3 * alpha - 1) / 4 + R * (1 + 2 * alpha) * (1 - a2 / 16) * d + d**2


@register_jitable
def eta_transfer(alpha, d, a2):
    """Collisional transfer by the first-order distribution: eta* gains eta_k* phi chi eta_transfer."""
    return (1 + alpha) / 2 + R / 2 * d * (1 + 3 * a2 / 32)


@register_jitable
def bulk_viscosity(alpha, d, a2):
    """Bulk viscosity gamma* = phi^2 chi bulk_viscosity (units of eta*); eta* gains half of it."""
    return 2 / math.pi * (R * (1 + alpha) * (1 - a2 / 16) + d)


@register_jitable
def zeta_u(alpha, d, a2):
    """Collisional part of zeta_1 (the div u term of the cooling rate): phi chi zeta_u."""
    return -1.5 * (1 - alpha**2) + 4 * R * alpha * (1 - a2 / 16) * d + 2 * d**2


@register_jitable
def kappa_source(alpha, d, a2, p):
    """Collisional source of the kinetic heat conductivity: its equation has (1 + 2 a2 - D p/2) - phi chi
    kappa_source."""
    return (-0.375 * (1 + alpha) ** 2 * ((2 * alpha - 1) + a2 * (1 + alpha))
            + d * (R * (-2.25 * alpha**2 - 3 * alpha - 0.375)
                   + R * a2 * (-27 * alpha**2 / 64 - 21 * alpha / 16 - 97 / 128) + 3 / 32 * p * (1 + alpha) ** 3)
            + d**2 * (-1.5 * (1 + alpha) + R * p * (9 * alpha**2 / 64 + 3 * alpha / 8 + 39 / 128))
            + d**3 * R * (a2 / 32 - 0.5)
            - d**4 * R * p / 32)


@register_jitable
def mu_source(alpha, d, a2):
    """Collisional source of the kinetic mu: its equation has a2 - phi chi (1 + beta/2) mu_source."""
    return (0.75 * alpha * (1 - alpha**2) - a2 * (3 * alpha**3 / 8 + 11 * alpha / 8 + 1.75)
            + d * (R * (1.5 - 3 * alpha**2) - R * a2 * (9 * alpha**2 / 16 + 47 / 32))
            - 3 * alpha * d**2
            + d**3 * R * (a2 / 8 - 2))


@register_jitable
def kappa_gradient(alpha, d, a2, p):
    """Collisional heat conductivity from the temperature gradient across a contact: phi^2 chi kappa_gradient."""
    return 2 / math.pi * (R * (1 + alpha) * (1 + 7 * a2 / 16) + d * (1 - R * (1 + alpha) * p / 8))


@register_jitable
def kappa_transfer(alpha, d, a2):
    """Collisional transfer of heat by the first-order distribution: kappa*, mu* gain phi chi kappa_transfer
    times their kinetic parts."""
    return 0.75 * (1 + alpha) + 0.75 * R * d * (1 - a2 / 32)


# --- normal solutions at finite density (docs/enskog.md#normal-solutions) -------------------------------
EXTRA_FIELDS = ("eta_b", "kappa_b", "mu_1", "mu_2", "mu_3")
N_EXTRA = len(EXTRA_FIELDS)


def _rates(alpha, d, a2, p):
    """Damping rates of the eta*, kappa*, mu* equations on the Enskog clock (docs/theory.md#transport-equations)."""
    z = cf.zeta(alpha, d, a2)
    r_eta = cf.nu_eta(alpha, d, a2) - z / 2
    r_kappa = cf.nu_kappa(alpha, d, a2) + d * cf.dzeta_total(alpha, d, a2, p) / 2 - 2 * z
    r_mu = cf.nu_mu(alpha, d, a2) - 1.5 * z
    return z, r_eta, r_kappa, r_mu


def _sources(alpha, d, a2, p, kappa_a, kappa_b, z):
    """Sources of the five basis equations (eta_b, kappa_b, mu_1, mu_2, mu_3)."""
    return (eta_source(alpha, d, a2) / 2, -kappa_source(alpha, d, a2, p), z * kappa_a, z * kappa_b,
            -mu_source(alpha, d, a2))


class EnskogNormalSolution:
    """The density-independent basis of the Enskog normal solutions of one alpha (docs/enskog.md#normal-solutions).

    On the Enskog clock ``s_E = chi s`` every kinetic coefficient obeys the dilute equation with a source
    that is linear in the density factors, so ``chi eta_k* = eta* + c1 eta_b``, ``chi kappa_k* = kappa* +
    c1 kappa_b`` and ``chi mu_k* = mu* + beta mu_1 + c1 (1 + beta) mu_2 + c_mu mu_3`` with the dilute
    eta*, kappa*, mu* and five basis fields (:data:`EXTRA_FIELDS`) that solve the dilute equations with the
    collisional sources.  State: the ``base`` state (the six fields of :mod:`.normal_solutions`, or the
    K-term state of :class:`~confgas.theory.sonine_transport.ExtendedNormalSolution` when ``base`` is one)
    followed by the five basis fields; :meth:`project` gives the six dilute fields and the five.
    """

    def __init__(self, alpha, base=None):
        self.alpha = alpha
        self.base = base
        self.base_size = ns.N_FIELDS if base is None else base.size
        self.size = self.base_size + N_EXTRA

    def _kappa(self, y):
        return y[3] if self.base is None else self.base.project(y[:self.base_size])[3]

    def rhs(self, alpha, d, y):
        """G(Delta*, Y) (``y`` 1-D, or the fields along axis 0)."""
        y = np.asarray(y, dtype=float)
        base = ns.rhs_s(alpha, d, y[:ns.N_FIELDS]) if self.base is None else self.base.rhs(alpha, d, y[:self.base_size])
        a2, p = y[0], y[1]
        z, r_eta, r_kappa, r_mu = _rates(alpha, d, a2, p)
        eb, kb, m1, m2, m3 = y[self.base_size:]
        src = _sources(alpha, d, a2, p, self._kappa(y), kb, z)
        extra = [src[0] - r_eta * eb, src[1] - r_kappa * kb, src[2] - r_mu * m1, src[3] - r_mu * m2, src[4] - r_mu * m3]
        return np.concatenate([base, np.stack(extra)]) if y.ndim == 2 else np.concatenate([base, extra])

    def extend(self, d, y6):
        """The state whose basis fields zero their rates at (Delta*, a2, p, kappa*) of the six fields ``y6``."""
        yb = np.asarray(y6, dtype=float) if self.base is None else self.base.extend(d, y6)
        a2, p = yb[0], yb[1]
        z, r_eta, r_kappa, r_mu = _rates(self.alpha, d, a2, p)
        kb = -kappa_source(self.alpha, d, a2, p) / r_kappa
        src = _sources(self.alpha, d, a2, p, self._kappa(yb), kb, z)
        return np.concatenate([yb, [src[0] / r_eta, kb, src[2] / r_mu, src[3] / r_mu, src[4] / r_mu]])

    def project(self, y):
        """The eleven tabulated fields: six dilute (a2, p, eta*, kappa*, mu*, eps) and the five basis fields."""
        y = np.asarray(y, dtype=float)
        base = y[:ns.N_FIELDS] if self.base is None else self.base.project(y[:self.base_size])
        return np.concatenate([base, y[self.base_size:]])


PIECES = ("eta", "eta_b", "eta_transfer", "bulk_viscosity", "kappa", "kappa_b", "kappa_transfer", "kappa_gradient",
          "mu", "mu_1", "mu_2", "mu_3", "zeta", "zeta1", "zeta_u", "pressure", "pressure_t")
N_PIECES = len(PIECES)
COMBINED = ("zeta", "eta", "kappa", "mu", "zeta1", "pressure", "bulk_viscosity", "c_n", "c_t")


@register_jitable
def pieces(alpha, d, y):
    """The functions of Delta* = ``d`` alone that the coefficients are made of (:data:`PIECES`), from the eleven
    fields ``y`` (indexed along the first axis) of :meth:`EnskogNormalSolution.project`: the dilute normal
    solutions, the basis fields, the collisional integrals, the dilute ``zeta*`` and ``zeta_1``, and
    ``pressure - (D/2) d pressure/dD`` (for ``C_T``).  Plain arithmetic: numpy arrays, floats, Numba kernels."""
    a2, p = y[0], y[1]
    pr = pressure(alpha, d, a2)
    return (y[2], y[6], eta_transfer(alpha, d, a2), bulk_viscosity(alpha, d, a2),
            y[3], y[7], kappa_transfer(alpha, d, a2), kappa_gradient(alpha, d, a2, p),
            y[4], y[8], y[9], y[10],
            cf.zeta(alpha, d, a2), cf.z_coef(alpha, d, a2) * y[5], zeta_u(alpha, d, a2),
            pr, pr - d / 2 * pressure_d(alpha, d, a2, p))


@register_jitable
def combine(q, chi, beta, phi):
    """The Enskog coefficients (:data:`COMBINED`) from the :func:`pieces` ``q`` at contact value ``chi``,
    ``beta = phi dln(chi)/dphi`` and packing fraction ``phi`` (docs/enskog.md#navier-stokes-coefficients):
    ``zeta0* = chi zeta*``, eta*, kappa*, mu*, zeta_1, ``p* = p/(n T)``, the bulk viscosity gamma*, and the
    pressure derivatives ``C_n = d(phi p*)/dphi``, ``C_T = p* + T dp*/dT`` (docs/enskog.md#linear-equations)."""
    c1 = phi * chi
    c2 = phi * c1
    transfer = 1 + c1 * q[6]
    eta = (q[0] + c1 * q[1]) / chi * (1 + c1 * q[2]) + c2 * q[3] / 2
    kappa = (q[4] + c1 * q[5]) / chi * transfer + c2 * q[7]
    mu = (q[8] + beta * q[9] + c1 * (1 + beta) * q[10] + c1 * (1 + beta / 2) * q[11]) / chi * transfer
    return (chi * q[12], eta, kappa, mu, q[13] + c1 * q[14], 1 + c1 * q[15], c2 * q[3],
            1 + c1 * (2 + beta) * q[15], 1 + c1 * q[16])


def coefficients(alpha, d, y, f: DensityFactors) -> dict:
    """Enskog coefficients at Delta* = ``d`` from the eleven fields ``y`` (along axis 0) of
    :meth:`EnskogNormalSolution.project` (:func:`pieces`, :func:`combine`), in the seed's units:
    zeta* and psi are chi times the dilute ones, nu_* the collision frequencies."""
    a2, p = y[0], y[1]
    c = dict(zip(COMBINED, combine(pieces(alpha, d, y), f.chi, f.beta, f.phi)))
    return dict(
        a2=a2, da2=p, **c, psi=f.chi * cf.psi(alpha, d, a2, p), nu_eta=f.chi * cf.nu_eta(alpha, d, a2),
        nu_kappa=f.chi * cf.nu_kappa(alpha, d, a2), k_perp=np.sqrt(np.clip(c["zeta"], 0.0, None) / (2 * c["eta"])),
    )
