"""Local transport prefactors per cell, from the Delta* table resampled once per evaluation.

Within one right-hand-side evaluation Delta*_H is fixed, so every cell's coefficients are
functions of the single variable ``D = Delta*_H/sqrt(T~)``.  :func:`resample` evaluates the table
(:func:`confgas.theory.lookup.coefficients`) on a uniform grid in D spanning the cells' range
(spacing <= ``H_D``), takes the node slopes from fifth-order finite differences and stores one
cubic per interval (Hermite data in the power basis: evaluated inline in three multiply-adds per
field, 4x faster per cell than calling :func:`confgas.theory.lookup.hermite`, measured).  It
checks every interval at its midpoint against the table; near the steady state Delta*_st, where
the normal solutions are only finitely smooth (docs/theory.md), it halves the spacing while more
than two intervals fail, and the cells of the intervals that still exceed ``RTOL`` of the
field's scale are looked up directly.  Per cell :func:`prefactors` then costs one square root,
one division and five cubics, ~10 ns, against ~0.2 µs for a direct lookup (measured in
``benchmarks/bench_pde.py``).

The prefactors are those of the reduced equations (docs/hydrodynamics.md):

    visc = sqrt(T~) eta*(D),   cond = sqrt(T~) kappa*(D)/2,   duf = T~^{3/2} mu*(D)/(2N),
    sink = N^2 T~^{3/2} zeta*(D)/2,   z1c = zeta_1(D) N T~/2,   pres = p*,   bulk = sqrt(T~) gamma*,
    sound = max((C_n + C_T^2)/2, p*^2/4),

with p* = 1, gamma* = 0 and sound = 1 in the dilute gas.  ``sound T~`` is the squared signal speed of the
wave-speed estimates of the Riemann solvers (:mod:`.weno`): the sound speed c^2 = T~ (C_n + C_T^2)/2 of the
Enskog equation of state (docs/enskog.md#nonlinear-equations), and at least the speed p* sqrt(T~)/2 that
keeps the Rusanov states admissible (Zhang & Shu: |w| + p/sqrt(2 N E_int)).

An Enskog table (docs/enskog.md) makes every coefficient a function of D and of the local packing
fraction phi = phi_H N as well: there the cubics are of the
density-independent pieces of :func:`confgas.theory.enskog.pieces` (17 functions of D), and per cell
:func:`confgas.theory.enskog.combine` assembles them with the cell's contact value chi(phi) and
beta = phi dln(chi)/dphi (:class:`LocalTransport` evaluates the closure, :func:`local_coefficients_dense`
the rest).  zeta* there is the local chi zeta*, the cooling of a cell of density N.
"""

import math

import numpy as np
from numba import njit

from ..theory import enskog, lookup
from ..theory import normal_solutions as ns
from . import equations as eq

H_D = 2e-3        # largest node spacing in D (interpolation error O(H_D^4) where smooth)
RTOL = 2e-9       # intervals whose midpoint error exceeds RTOL x field scale are looked up directly
                  # (the table itself is accurate to 2.5e-9 of each field's scale, TransportTable)
SCALE_FLOOR = 0.1  # field scale = max(|field| over the nodes, SCALE_FLOOR): zeta* vanishes at
                   # Delta*_st and zeta_1 at Delta* -> 0, where a relative error means nothing
N_TRANSPORT = 5   # eta, kappa, mu, zeta, zeta1: the fields resampled from a dilute table
FIELDS = (3, 4, 5, 2, 6)   # their indices in lookup.COEFF_FIELDS
# an Enskog table resamples the enskog.N_PIECES functions of enskog.pieces instead
# first-derivative weights (x 12 h) on five equispaced nodes, for the node at position p = 0..4
_FD5 = np.array([[-25.0, 48.0, -36.0, 16.0, -3.0], [-3.0, -10.0, 18.0, -6.0, 1.0],
                 [1.0, -8.0, 0.0, 8.0, -1.0], [-1.0, 6.0, -18.0, 10.0, 3.0],
                 [3.0, -16.0, 36.0, -48.0, 25.0]]) / 12.0
OK, OUT_OF_TABLE = eq.OK, eq.OUT_OF_TABLE


@njit(cache=True)
def is_dense(kd):
    """True for an Enskog table (eleven tabulated fields)."""
    return kd[5].shape[1] > ns.N_FIELDS


@njit(cache=True)
def work_arrays(kd, n_refine):
    """(poly, direct) work arrays of :func:`resample`: the whole table range at spacing H_D, or
    ``n_refine`` intervals, whichever is more."""
    n = max(int(math.ceil(kd[0][lookup.D_MAX] / H_D)) + 8, n_refine)
    return np.empty((n, enskog.N_PIECES if is_dense(kd) else N_TRANSPORT, 4)), np.empty(n, dtype=np.bool_)


@njit(cache=True)
def _values(kd, d, c, out, row):
    """The resampled fields at Delta* = d into ``out[row]``: (eta, kappa, mu, zeta, zeta1) of a dilute table,
    :func:`confgas.theory.enskog.pieces` of an Enskog one; ``c`` is work space of N_COEFF."""
    if not is_dense(kd):
        status = lookup.coefficients(kd[0], kd[1], kd[2], kd[3], kd[4], kd[5], d, c)
        for f in range(N_TRANSPORT):
            out[row, f] = c[FIELDS[f]]
        return status
    y = np.empty(kd[5].shape[1])
    status = lookup.normal_solution(kd[0], kd[1], kd[2], kd[3], kd[4], kd[5], d, y)
    if status == lookup.OK:
        q = enskog.pieces(kd[0][lookup.ALPHA], d, y)
        for f in range(enskog.N_PIECES):
            out[row, f] = q[f]
    return status


@njit(cache=True)
def _fit(kd, lo, h, n, poly, direct):
    """Cubics on the n intervals of the grid lo + i h, and their midpoint check (:func:`resample`);
    returns (status, number of intervals marked ``direct``)."""
    nf = poly.shape[1]
    y = np.empty((n + 1, nf))
    mid = np.empty((1, nf))
    c = np.empty(lookup.N_COEFF)
    for i in range(n + 1):
        if _values(kd, lo + i * h, c, y, i) != lookup.OK:
            return OUT_OF_TABLE, n
    scale = np.full(nf, SCALE_FLOOR)
    for i in range(n + 1):
        for f in range(nf):
            scale[f] = max(scale[f], abs(y[i, f]))
    slope = np.empty((n + 1, nf))   # h dY/dD
    for i in range(n + 1):
        s = min(max(i - 2, 0), n - 4)
        for f in range(nf):
            acc = 0.0
            for q in range(5):
                acc += _FD5[i - s, q] * y[s + q, f]
            slope[i, f] = acc
    flagged = 0
    for k in range(n):
        _values(kd, lo + (k + 0.5) * h, c, mid, 0)
        direct[k] = False
        for f in range(nf):
            y0, y1, m0, m1 = y[k, f], y[k + 1, f], slope[k, f], slope[k + 1, f]
            poly[k, f, 0] = y0
            poly[k, f, 1] = m0
            poly[k, f, 2] = 3.0 * (y1 - y0) - 2.0 * m0 - m1
            poly[k, f, 3] = 2.0 * (y0 - y1) + m0 + m1
            half = y0 + 0.5 * (m0 + 0.5 * (poly[k, f, 2] + 0.5 * poly[k, f, 3]))
            if abs(half - mid[0, f]) > RTOL * scale[f]:
                direct[k] = True
        flagged += direct[k]
    return OK, flagged


@njit(cache=True)
def resample(kd, d_lo, d_hi, poly, direct, n_refine):
    """Cubics of the fields of :func:`_values` on a uniform D grid covering [d_lo, d_hi].

    Fills ``poly[k, f, :]`` (coefficients in t = (D - d0)/h - k) and ``direct[k]`` for the
    intervals k < n.  The spacing starts at <= H_D and is halved while more than two intervals
    fail the midpoint check (near Delta*_st, where the normal solutions are finitely smooth),
    up to ``n_refine`` intervals.  Returns ``(status, d0, 1/h, n)``; status OUT_OF_TABLE if the
    range leaves the table.
    """
    d_max = kd[0][lookup.D_MAX]
    if not (d_lo > 0.0 and d_hi <= d_max):
        return OUT_OF_TABLE, d_lo, 1.0, 1
    width = max(d_hi - d_lo, 1e-9 * d_hi)
    lo = min(d_lo, d_max - width)
    n = min(max(4, int(math.ceil(width / H_D))), poly.shape[0])
    while True:
        status, flagged = _fit(kd, lo, width / n, n, poly, direct)
        if status != OK or flagged <= 2 or 2 * n > min(n_refine, poly.shape[0]):
            return status, lo, n / width, n
        n *= 2


@njit(inline="always", error_model="numpy")
def interval(d_h, t_cell, d0, inv_h, n):
    """(1/sqrt(T~), interval index k, position t in [0, 1]) of a cell on :func:`resample`'s grid."""
    q = 1.0 / math.sqrt(t_cell)
    u = (d_h * q - d0) * inv_h
    k = min(max(int(u), 0), n - 1)
    return q, k, min(max(u - k, 0.0), 1.0)


@njit(inline="always", error_model="numpy")
def scaled(n_cell, t_cell, q, eta, kap, mu, zeta, zeta1):
    """(visc, cond, duf, sink, z1c) from the reduced coefficients (module docstring)."""
    st = t_cell * q
    tst = t_cell * st
    return (st * eta, 0.5 * st * kap, 0.5 * tst * mu / n_cell, 0.5 * n_cell * n_cell * tst * zeta,
            0.5 * zeta1 * n_cell * t_cell)


@njit(inline="always", error_model="numpy")
def prefactors(d_h, n_cell, t_cell, d0, inv_h, n, poly):
    """(visc, cond, duf, sink, z1c) of one cell from the cubics of :func:`resample` (its
    ``direct`` intervals are corrected afterwards by :func:`correct_direct`)."""
    q, k, t = interval(d_h, t_cell, d0, inv_h, n)
    return scaled(n_cell, t_cell, q,
                  poly[k, 0, 0] + t * (poly[k, 0, 1] + t * (poly[k, 0, 2] + t * poly[k, 0, 3])),
                  poly[k, 1, 0] + t * (poly[k, 1, 1] + t * (poly[k, 1, 2] + t * poly[k, 1, 3])),
                  poly[k, 2, 0] + t * (poly[k, 2, 1] + t * (poly[k, 2, 2] + t * poly[k, 2, 3])),
                  poly[k, 3, 0] + t * (poly[k, 3, 1] + t * (poly[k, 3, 2] + t * poly[k, 3, 3])),
                  poly[k, 4, 0] + t * (poly[k, 4, 1] + t * (poly[k, 4, 2] + t * poly[k, 4, 3])))


@njit(cache=True, error_model="numpy")
def correct_direct(prim, d_h, kd, coef, d0, inv_h, n, direct):
    """Overwrite ``coef`` by direct table lookups in the cells whose interval is ``direct``."""
    if not direct[:n].any():
        return
    c = np.empty(lookup.N_COEFF)
    for i in range(prim.shape[1]):
        for j in range(prim.shape[2]):
            q, k, _ = interval(d_h, prim[3, i, j], d0, inv_h, n)
            if direct[k]:
                lookup.coefficients(kd[0], kd[1], kd[2], kd[3], kd[4], kd[5], d_h * q, c)
                coef[0, i, j], coef[1, i, j], coef[2, i, j], coef[3, i, j], coef[4, i, j] = scaled(
                    prim[0, i, j], prim[3, i, j], q, c[3], c[4], c[5], c[2], c[6])


@njit(cache=True)
def d_range(prim, d_h):
    """(smallest, largest) local D = d_h/sqrt(T~) over the cells (T~ = prim[3])."""
    t_min, t_max = math.inf, 0.0
    for v in prim[3].flat:
        t_min = min(t_min, v)
        t_max = max(t_max, v)
    return d_h / math.sqrt(t_max), d_h / math.sqrt(t_min)


@njit(cache=True, error_model="numpy")
def local_coefficients(prim, d_h, kd, coef):
    """Fill ``coef[:, i, j]`` = (visc, cond, duf, sink, z1c, 1, 0, 1) per cell from a dilute table; ``prim`` = (N,
    w_x, w_y, T~).  Returns ``(status, flat index of a bad cell)`` (OUT_OF_TABLE at the coldest cell if the
    cells' D range leaves the table)."""
    nx, ny = prim.shape[1], prim.shape[2]
    n_refine = max(64, nx * ny // 16)   # refinement costs at most ~1/8 table lookup per cell
    poly, direct = work_arrays(kd, n_refine)
    d_lo, d_hi = d_range(prim, d_h)
    status, d0, inv_h, n = resample(kd, d_lo, d_hi, poly, direct, n_refine)
    if status != OK:
        return status, int(np.argmin(prim[3]))
    for i in range(nx):
        for j in range(ny):
            coef[0, i, j], coef[1, i, j], coef[2, i, j], coef[3, i, j], coef[4, i, j] = prefactors(
                d_h, prim[0, i, j], prim[3, i, j], d0, inv_h, n, poly)
            coef[5, i, j], coef[6, i, j], coef[7, i, j] = 1.0, 0.0, 1.0
    correct_direct(prim, d_h, kd, coef, d0, inv_h, n, direct)
    return OK, -1


@njit(cache=True, error_model="numpy")
def local_coefficients_dense(prim, d_h, kd, phi, chi, beta, coef):
    """Fill ``coef[:, i, j]`` = (visc, cond, duf, sink, z1c, pres, bulk, sound) per cell from an Enskog table, with the
    cells' packing fraction ``phi``, contact value ``chi`` and ``beta = phi dln(chi)/dphi`` (module docstring);
    returns as :func:`local_coefficients`."""
    nx, ny = prim.shape[1], prim.shape[2]
    n_refine = max(64, nx * ny // 16)
    poly, direct = work_arrays(kd, n_refine)
    d_lo, d_hi = d_range(prim, d_h)
    status, d0, inv_h, n = resample(kd, d_lo, d_hi, poly, direct, n_refine)
    if status != OK:
        return status, int(np.argmin(prim[3]))
    q = np.empty(enskog.N_PIECES)
    work = np.empty((1, enskog.N_PIECES))
    c = np.empty(lookup.N_COEFF)
    for i in range(nx):
        for j in range(ny):
            n_cell, t_cell = prim[0, i, j], prim[3, i, j]
            r, k, t = interval(d_h, t_cell, d0, inv_h, n)
            if direct[k]:
                _values(kd, d_h * r, c, work, 0)
                for f in range(enskog.N_PIECES):
                    q[f] = work[0, f]
            else:
                for f in range(enskog.N_PIECES):
                    q[f] = poly[k, f, 0] + t * (poly[k, f, 1] + t * (poly[k, f, 2] + t * poly[k, f, 3]))
            zeta, eta, kappa, mu, zeta1, pres, bulk, c_n, c_t = enskog.combine(q, chi[i, j], beta[i, j], phi[i, j])
            coef[0, i, j], coef[1, i, j], coef[2, i, j], coef[3, i, j], coef[4, i, j] = scaled(
                n_cell, t_cell, r, eta, kappa, mu, zeta, zeta1)
            coef[5, i, j], coef[6, i, j] = pres, t_cell * r * bulk
            coef[7, i, j] = max(0.5 * (c_n + c_t * c_t), 0.25 * pres * pres)
    return OK, -1


@njit(cache=True)
def cell_coefficients(prim, d_h, kd, dens, coef):
    """:func:`local_coefficients` of a dilute table, :func:`local_coefficients_dense` of an Enskog one with
    ``dens`` = (phi, chi, beta) per cell (:meth:`LocalTransport.density_fields`; ignored if dilute)."""
    if is_dense(kd):
        return local_coefficients_dense(prim, d_h, kd, dens[0], dens[1], dens[2], coef)
    return local_coefficients(prim, d_h, kd, coef)


@njit(cache=True)
def diffusivity_bounds(prim, coef):
    """(min, max) over the cells of the kinematic viscosity visc/N (of omega), of the heat diffusivity
    2 cond/N (of T~) and of the longitudinal viscosity (visc + bulk)/N: ``(nu_min, nu_max, chi_min, chi_max,
    lam_min, lam_max)``."""
    nu_lo, nu_hi, chi_lo, chi_hi, lam_lo, lam_hi = math.inf, 0.0, math.inf, 0.0, math.inf, 0.0
    for i in range(prim.shape[1]):
        for j in range(prim.shape[2]):
            nu, chi = coef[0, i, j] / prim[0, i, j], 2.0 * coef[1, i, j] / prim[0, i, j]
            lam = nu + coef[6, i, j] / prim[0, i, j]
            nu_lo, nu_hi = min(nu_lo, nu), max(nu_hi, nu)
            chi_lo, chi_hi = min(chi_lo, chi), max(chi_hi, chi)
            lam_lo, lam_hi = min(lam_lo, lam), max(lam_hi, lam)
    return nu_lo, nu_hi, chi_lo, chi_hi, lam_lo, lam_hi


NO_DENSITY = (np.zeros((0, 0)),) * 3   # the (phi, chi, beta) argument of a dilute table


class LocalTransport:
    """The per-cell prefactors of one :class:`~confgas.theory.TransportTable` (module docstring): the dilute
    table's, or an Enskog table's at the local packing fraction ``phi_H N`` with the table's closure.

    Attributes:
        kd: the table's ``kernel_data``.
        phi_h: the packing fraction of the mean density (0 dilute).
    """

    def __init__(self, table):
        self.kd = table.kernel_data
        self.phi_h = table.factors.phi
        self.closure = enskog.CONTACT_VALUES[table.factors.contact]

    def density_fields(self, n):
        """``(status, cell, (phi, chi, beta))`` of the density field ``n`` = N (cells): the packing fraction, the
        contact value and ``phi dln(chi)/dphi``; status TOO_DENSE at the densest cell where phi_H N exceeds the
        closure's ``phi_max``.  Empty arrays for a dilute table."""
        if self.phi_h == 0.0:
            return OK, -1, NO_DENSITY
        densest = self.too_dense(n)
        if densest >= 0:
            return eq.TOO_DENSE, densest, NO_DENSITY
        phi = self.phi_h * n
        return OK, -1, (phi, self.closure.chi(phi), self.closure.dlog(phi))

    def too_dense(self, n) -> int:
        """Flat index of the densest cell of ``n`` = N if its packing fraction phi_H N exceeds the closure's
        ``phi_max``, else -1 (always for a dilute table)."""
        densest = int(np.argmax(n))
        return densest if not self.phi_h * n.flat[densest] <= self.closure.phi_max else -1

    def fill(self, prim, d_h, coef):
        """``coef`` (eq.N_COEF, nx, ny) of the primitive fields ``prim`` at Delta*_H = ``d_h``
        (:func:`cell_coefficients`); returns ``(status, flat index of a bad cell)``."""
        status, where, dens = self.density_fields(prim[0])
        if status != OK:
            return status, where
        return cell_coefficients(prim, d_h, self.kd, dens, coef)

    def diffusivities(self, u, d_h):
        """:func:`diffusivity_bounds` of the conservative state ``u``; NaN if ``u`` is unphysical."""
        prim = np.empty((4, u.shape[1], u.shape[2]))
        coef = np.empty((eq.N_COEF, u.shape[1], u.shape[2]))
        if eq.primitives(u, prim)[0] != eq.OK or self.fill(prim, d_h, coef)[0] != OK:
            return (math.nan,) * 6
        return diffusivity_bounds(prim, coef)
