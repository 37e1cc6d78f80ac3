"""Numba evaluation of a tabulated normal solution (the path the PDE kernels call).

A table is the tuple ``(meta, y_cool, m_cool, y_heat, m_heat, special)`` built by
:class:`confgas.theory.TransportTable` (``table.kernel_data``):

* ``meta`` (float64[N_META]): alpha, Delta*_st, and per branch the uniform x grid (x0, h, n), then
  the largest tabulated Delta*;
* ``y_*``, ``m_*`` (float64[n, 6]; [n, 11] for an Enskog table, :mod:`.enskog`): values ``Y = (a2, p,
  eta, kappa, mu, eps[, eta_b, kappa_b, mu_1, mu_2, mu_3])`` and ``dY/dx`` on
  the grid, interpolated by cubic Hermite polynomials in x (x(Delta*) of
  :class:`confgas.theory.normal_solutions.Branch`);
* ``special`` (float64[3, n_fields]): Y at Delta* -> 0, its slope dY/dDelta* there, and Y at the steady
  state (used within the gap |Delta* - Delta*_st| < GAP Delta*_st).

:func:`coefficients` fills ``out`` with :data:`COEFF_FIELDS` and returns a status code
(:data:`OK`, :data:`ABOVE_RANGE`, :data:`NOT_TABULATED`, :data:`INVALID`); it never returns
garbage silently.
"""

import math
from pathlib import Path

import numpy as np
from numba import njit

from ..numba_cache import refresh
from . import closed_forms as cf
from .normal_solutions import D_START, GAP

COEFF_FIELDS = ("a2", "da2", "zeta", "eta", "kappa", "mu", "zeta1", "psi")
N_COEFF = len(COEFF_FIELDS)

# layout of ``meta``
ALPHA, D_ST, X0_COOL, H_COOL, N_COOL, X0_HEAT, H_HEAT, N_HEAT, D_MAX = range(9)
N_META = 9
# status codes
OK, ABOVE_RANGE, NOT_TABULATED, INVALID = 0, 1, 2, 3

_zeta = njit(cache=True)(cf.zeta)
_z_coef = njit(cache=True)(cf.z_coef)
_psi = njit(cache=True)(cf.psi)


@njit(cache=True)
def hermite(x, x0, h, y, m, out):
    """Cubic Hermite interpolation on a uniform grid; ``x`` is clipped to the grid ends (the
    caller guarantees it lies within one rounding error of them)."""
    n = y.shape[0]
    u = (x - x0) / h
    i = min(max(int(math.floor(u)), 0), n - 2)
    t = min(max(u - i, 0.0), 1.0)
    t2 = t * t
    t3 = t2 * t
    h00 = 2 * t3 - 3 * t2 + 1
    h10 = t3 - 2 * t2 + t
    h01 = -2 * t3 + 3 * t2
    h11 = t3 - t2
    for f in range(y.shape[1]):
        out[f] = h00 * y[i, f] + h01 * y[i + 1, f] + h * (h10 * m[i, f] + h11 * m[i + 1, f])


@njit(cache=True)
def normal_solution(meta, y_cool, m_cool, y_heat, m_heat, special, d, out):
    """Fill ``out`` with the tabulated fields Y(Delta* = d) (six, or eleven for an Enskog table); return a
    status code."""
    if not (d > 0.0) or not math.isfinite(d):
        return INVALID
    if d > meta[D_MAX]:
        return ABOVE_RANGE
    d_st = meta[D_ST]
    if d < D_START:   # Y_HCS + d Y1: exact to O(D_START^2)
        if meta[N_COOL] == 0 and d_st > 0.0:
            return NOT_TABULATED
        for f in range(special.shape[1]):
            out[f] = special[0, f] + d * special[1, f]
        return OK
    if abs(d - d_st) <= GAP * d_st:
        for f in range(special.shape[1]):
            out[f] = special[2, f]
        return OK
    if d < d_st:
        if meta[N_COOL] == 0:
            return NOT_TABULATED
        hermite(math.log(d / (d_st - d)), meta[X0_COOL], meta[H_COOL], y_cool, m_cool, out)
    else:
        if meta[N_HEAT] == 0:
            return NOT_TABULATED
        hermite(math.log(d - d_st), meta[X0_HEAT], meta[H_HEAT], y_heat, m_heat, out)
    return OK


@njit(cache=True)
def coefficients(meta, y_cool, m_cool, y_heat, m_heat, special, d, out):
    """Fill ``out`` with COEFF_FIELDS = (a2, da2, zeta, eta, kappa, mu, zeta1, psi) at Delta* = d."""
    y = np.empty(special.shape[1])
    status = normal_solution(meta, y_cool, m_cool, y_heat, m_heat, special, d, y)
    if status != OK:
        return status
    alpha = meta[ALPHA]
    a2, p = y[0], y[1]
    out[0] = a2
    out[1] = p
    out[2] = _zeta(alpha, d, a2)
    out[3] = y[2]
    out[4] = y[3]
    out[5] = y[4]
    out[6] = _z_coef(alpha, d, a2) * y[5]
    out[7] = _psi(alpha, d, a2, p)
    return OK


@njit(cache=True)
def coefficients_many(meta, y_cool, m_cool, y_heat, m_heat, special, d):
    """Vectorised :func:`coefficients`: returns (values[len(d), N_COEFF], status[len(d)])."""
    n = d.shape[0]
    values = np.empty((n, N_COEFF))
    status = np.empty(n, dtype=np.int64)
    for i in range(n):
        status[i] = coefficients(meta, y_cool, m_cool, y_heat, m_heat, special, d[i], values[i])
    return values, status


@njit(cache=True)
def normal_solutions_many(meta, y_cool, m_cool, y_heat, m_heat, special, d):
    """Vectorised :func:`normal_solution`: returns (values[len(d), n_fields], status[len(d)])."""
    n = d.shape[0]
    values = np.empty((n, special.shape[1]))
    status = np.empty(n, dtype=np.int64)
    for i in range(n):
        status[i] = normal_solution(meta, y_cool, m_cool, y_heat, m_heat, special, d[i], values[i])
    return values, status


# the kernels embed closed_forms and the constants of normal_solutions: recompile when they change
refresh([_zeta, _z_coef, _psi, hermite, normal_solution, coefficients, coefficients_many, normal_solutions_many],
        [Path(cf.__file__), Path(__file__).parent / "normal_solutions.py"])
