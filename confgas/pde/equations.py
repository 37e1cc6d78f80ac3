"""Pointwise physics of the nonlinear Navier–Stokes equations (docs/hydrodynamics.md#nonlinear-equations) in the scaled
variables.

State (conservative, per cell): ``N = n/n_H``, ``M = N omega`` (omega = u/v0_H, seed (2.13)),
``E = N T~/2 + N |omega|^2/2`` with ``T~ = T/T_H(s)``; length unit l = 1/(n_H sigma), time s
(seed (2.15)–(2.16)).  Writing docs/hydrodynamics.md#nonlinear-equations with the time-dependent reference n_H, T_H(s)
gives

    dN/ds = -div(N omega)
    dM/ds = -div(N omega omega + P) + (zeta*_H/2) M
    dE/ds = -div(E omega + P.omega + J) - (N sqrt(T~) zeta*(D) + zeta_1(D) div omega) N T~/2 + zeta*_H E

with ``P = (N T~/2) I - sqrt(T~) eta*(D) [grad omega + grad omega^T - (div omega) I]``,
``J = -(1/2)[sqrt(T~) kappa*(D) grad T~ + (T~^{3/2}/N) mu*(D) grad N]`` and the local
``D = Delta*_H(s)/sqrt(T~)``.  The terms ``zeta*_H M/2`` and ``zeta*_H E`` come from
``d v0_H/ds = -(zeta*_H/2) v0_H``; the homogeneous state ``(1, 0, 1/2)`` is an exact fixed point.
Linearised, these equations are exactly (2.18)–(2.20) (docs/hydrodynamics.md#linear-equations).

The kernels here are shared by the finite-volume (:mod:`.fd`, :mod:`.fv`) and
spectral (:mod:`.spectral`) discretisations; they take the table's ``kernel_data`` tuple as an argument
so the on-disk Numba cache is used.
"""

import math

import numpy as np
from numba import njit

from ..theory import enskog, lookup

FIELDS = ("n", "m_x", "m_y", "e")          # conservative state, in this order
N_COEF = 8                                  # visc, cond, dufour, sink, zeta1, pressure, bulk, sound (transport.py)

# status codes of the kernels (first bad cell is reported alongside)
OK = 0
BAD_DENSITY = 1
BAD_TEMPERATURE = 2
NOT_FINITE = 3
OUT_OF_TABLE = 4
TOO_DENSE = 5
CAUSES = {
    BAD_DENSITY: "density n/n_H <= 0",
    BAD_TEMPERATURE: "temperature T/T_H <= 0",
    NOT_FINITE: "non-finite field value (NaN or inf)",
    OUT_OF_TABLE: "local Delta* outside the transport table",
    TOO_DENSE: "local packing fraction beyond the Enskog gas (phi > phi_max of the closure)",
}


@njit(cache=True)
def primitives(u, prim):
    """Primitive fields ``prim = (N, omega_x, omega_y, T~)`` of the conservative state ``u``.

    Returns ``(status, flat index of the first bad cell)``.
    """
    nx, ny = u.shape[1], u.shape[2]
    code = np.zeros(nx, dtype=np.int64)
    first = np.zeros(nx, dtype=np.int64)
    for i in range(nx):
        for j in range(ny):
            n, mx, my, e = u[0, i, j], u[1, i, j], u[2, i, j], u[3, i, j]
            if not (math.isfinite(n) and math.isfinite(mx) and math.isfinite(my) and math.isfinite(e)):
                code[i], first[i] = NOT_FINITE, j
                break
            if not n > 0.0:
                code[i], first[i] = BAD_DENSITY, j
                break
            wx, wy = mx / n, my / n
            t = 2.0 * e / n - wx * wx - wy * wy
            if not t > 0.0:
                code[i], first[i] = BAD_TEMPERATURE, j
                break
            prim[0, i, j], prim[1, i, j], prim[2, i, j], prim[3, i, j] = n, wx, wy, t
    for i in range(nx):
        if code[i] != OK:
            return code[i], i * ny + first[i]
    return OK, -1


@njit(cache=True)
def flux(a, n, wx, wy, t, pres, visc, bulk, cond, duf, dwxx, dwxy, dwyx, dwyy, dta, dna):
    """Fluxes of (N, M_x, M_y, E) through a face with normal along axis ``a`` (0: x, 1: y).

    ``pres`` = p* = p/(n T) (1 dilute), ``bulk`` = sqrt(T~) gamma* (0 dilute); ``dwxy`` = d omega_x/dy etc.;
    ``dta``, ``dna`` are the derivatives of T~ and N along ``a``.
    """
    div = dwxx + dwyy
    p = 0.5 * n * t * pres
    if a == 0:
        wa = wx
        pax = p - visc * (2 * dwxx - div) - bulk * div
        pay = -visc * (dwxy + dwyx)
    else:
        wa = wy
        pax = -visc * (dwxy + dwyx)
        pay = p - visc * (2 * dwyy - div) - bulk * div
    e = 0.5 * n * t + 0.5 * n * (wx * wx + wy * wy)    # E: the internal energy is kinetic, N T~/2, at any density
    fn = n * wa
    fmx = fn * wx + pax
    fmy = fn * wy + pay
    fe = e * wa + pax * wx + pay * wy - cond * dta - duf * dna
    return fn, fmx, fmy, fe


@njit(cache=True)
def add_sources(u, coef, div_w, zeta_h, out):
    """Add the local sources to ``out``: cooling ``-(sink + zeta_1 N T~/2 div omega)`` and the
    rescaling terms ``(zeta*_H/2) M``, ``zeta*_H E``."""
    nx, ny = u.shape[1], u.shape[2]
    for i in range(nx):
        for j in range(ny):
            out[1, i, j] += 0.5 * zeta_h * u[1, i, j]
            out[2, i, j] += 0.5 * zeta_h * u[2, i, j]
            out[3, i, j] += zeta_h * u[3, i, j] - coef[3, i, j] - coef[4, i, j] * div_w[i, j]


def local_coefficients_reference(table, n, d):
    """The transport coefficients of ``table`` in cells of density ``n`` = N and local Delta* = ``d`` (arrays), as a
    dict of arrays (the :class:`~confgas.theory.Coefficients` fields): the dilute table at Delta* = d, or the
    Enskog coefficients at the local density ``n table.density`` (docs/enskog.md).  Plain numpy, for tests."""
    if table.density == 0:
        return vars(table(d))
    f, shape = table.factors, d.shape
    cv = enskog.CONTACT_VALUES[f.contact]
    phi = f.phi * np.ravel(n)
    y, _ = lookup.normal_solutions_many(*table.kernel_data, np.ascontiguousarray(np.ravel(d)))
    local = enskog.DensityFactors(f.density * np.ravel(n), phi, cv.chi(phi), cv.dlog(phi), f.contact)
    return {k: np.reshape(v, shape) for k, v in enskog.coefficients(table.alpha, np.ravel(d), y.T, local).items()}


def rhs_reference(u, grad, d_h, table, chain_rule=False):
    """Plain-numpy right-hand side for testing the compiled ones.

    Args:
        u: conservative state (4, nx, ny).
        grad: callable ``grad(f) -> (df/dx, df/dy)`` and the matching divergence is taken as
            ``grad(Fx)[0] + grad(Fy)[1]`` (so the check is of the physics, with any consistent
            derivative, e.g. spectral).
        d_h: Delta*_H at this time.
        table: :class:`confgas.theory.TransportTable` (dilute, or Enskog: docs/enskog.md).
        chain_rule: take the gradients of omega and T~ from those of N, M, E (grad omega = (grad M - omega grad N)/N,
            grad T~ = 2 (grad E - (E/N) grad N)/N - 2 omega.grad omega: the spectral scheme's way), not ``grad`` of
            the primitives themselves.
    """
    n = u[0]
    wx, wy = u[1] / n, u[2] / n
    t = 2 * u[3] / n - wx ** 2 - wy ** 2
    dn = grad(n)
    if chain_rule:
        dm = [grad(u[1]), grad(u[2])]
        dw = [[(dm[b][a] - w_b * dn[a]) / n for a in range(2)] for b, w_b in enumerate((wx, wy))]
        de = grad(u[3])
        dt = [2 * (de[a] - u[3] / n * dn[a]) / n - 2 * (wx * dw[0][a] + wy * dw[1][a]) for a in range(2)]
    else:
        dw, dt = [grad(wx), grad(wy)], grad(t)
    c = local_coefficients_reference(table, n, d_h / np.sqrt(t))
    zeta_h = float(table(d_h).zeta)
    visc, bulk = np.sqrt(t) * c["eta"], np.sqrt(t) * c["bulk_viscosity"]
    (dwxx, dwxy), (dwyx, dwyy) = dw
    div = dwxx + dwyy
    tau = [[visc * (2 * dwxx - div) + bulk * div, visc * (dwxy + dwyx)],
           [visc * (dwxy + dwyx), visc * (2 * dwyy - div) + bulk * div]]
    p = n * t * c["pressure"] / 2
    w = [wx, wy]
    e = u[3]
    out = np.empty_like(u)
    out[0] = -sum(grad(n * w[a])[a] for a in range(2))
    for b in range(2):
        out[1 + b] = -sum(grad(n * w[a] * w[b] + p * (a == b) - tau[a][b])[a] for a in range(2)) + zeta_h / 2 * u[1 + b]
    q = [(e + p) * w[a] - tau[a][0] * wx - tau[a][1] * wy
         - 0.5 * np.sqrt(t) * c["kappa"] * dt[a] - 0.5 * t ** 1.5 * c["mu"] / n * dn[a] for a in range(2)]
    out[3] = (-(grad(q[0])[0] + grad(q[1])[1]) - (n * np.sqrt(t) * c["zeta"] + c["zeta1"] * div) * n * t / 2
              + zeta_h * e)
    return out
