"""Shock-capturing finite-volume discretisation (scheme ``"fv"``) on a periodic Cartesian grid.

Same cells, face layout and dissipative fluxes as :mod:`.fd`: the viscous stress, heat and
Dufour fluxes are :func:`confgas.pde.equations.flux` with the compact face derivatives
(:func:`confgas.pde.fd.face_derivatives`) and face means of omega and of the transport
prefactors; the zeta_1 source uses the central div omega (:func:`confgas.pde.fd.central_divergence`).

The Euler part (advection and pressure) is upwinded instead of centred: the primitive fields
``(N, omega_x, omega_y, T~)`` are reconstructed to both sides of every face from the cell values
with minmod limited slopes (MUSCL), and the face flux is the Rusanov (local Lax–Friedrichs) flux

    F = [F_E(q_L) + F_E(q_R)]/2 - (s/2) (U(q_R) - U(q_L)),   s = max(|omega_a| + c) over L, R,

with ``U = (N, N omega, N T~/2 + N |omega|^2/2)`` and the sound speed of the Euler part of
docs/hydrodynamics.md#nonlinear-equations
in these units: the pressure is ``p = N T~/2`` and the internal energy ``N T~/2 = p/(gamma - 1)``
with ``gamma = (d + 2)/d = 2`` (d = 2), so ``c^2 = gamma p/N = T~``.  This is the linear sound
speed of docs/hydrodynamics.md#linear-equations without the collisional zeta_1 correction: (2.18)–(2.20) give
``omega^2 = k^2 (1 + zeta_1/2)`` at T~ = 1, and zeta_1 enters here through the non-conservative
source ``-zeta_1 (N T~/2) div omega``, not through the flux.

The minmod slope (the one-sided difference a or b of smaller modulus, 0 if they differ in sign)
keeps a face value between the two neighbouring cell values: the reconstructed N and T~ are
positive wherever the cell values are.  In smooth monotone flow the slope is a one-sided
difference, exact for linear profiles (2nd order); at extrema and shocks it drops to zero, and
the flux is first-order upwind there.  Minmod rather than van Leer (2 a b/(a + b)): with van
Leer the MD-started alpha = 0.7 spontaneous run (64^2, L = 10) develops single-cell dips of T~
at an oblique front between hot dilute and cold dense gas (T~ 5 vs 0.3, N 0.4 vs 10) and stops
at s = 13.5 (local Delta* outside the table); with minmod it runs to s = 40.  At a
checkerboard every cell is an extremum, the slopes vanish and the Rusanov term damps it at the
rate ~ 2 s/h per axis, so no Rhie–Chow term is needed.

The update is the difference of face fluxes (:func:`confgas.pde.fd.flux_divergence`): sum(N) is
conserved to round-off and sum(M) changes only by the homogeneous factor (zeta*_H/2) sum(M).

The limiter makes the scheme's linearisation state dependent (it is no Fourier symbol), so the
IMEX solver, whose implicit part is the scheme's exact linearisation, is not offered for it
(``linearised = False``).
"""

import math

import numpy as np
from numba import njit

from . import equations as eq
from . import fd
from .schemes import Discretisation, register


@njit(cache=True)
def minmod(a, b):
    """Minmod limited slope from the one-sided differences ``a`` (backward) and ``b`` (forward)."""
    if a * b <= 0.0:
        return 0.0
    return a if abs(a) < abs(b) else b


@njit(cache=True)
def limited_slopes(prim, slopes):
    """``slopes[a, f, i, j]``: limited difference (per cell, not per length) of primitive ``f``
    along axis ``a``."""
    nf, nx, ny = prim.shape
    for f in range(nf):
        for i in range(nx):
            im, ip = (i - 1) % nx, (i + 1) % nx
            for j in range(ny):
                jm, jp = (j - 1) % ny, (j + 1) % ny
                q = prim[f, i, j]
                slopes[0, f, i, j] = minmod(q - prim[f, im, j], prim[f, ip, j] - q)
                slopes[1, f, i, j] = minmod(q - prim[f, i, jm], prim[f, i, jp] - q)


@njit(cache=True)
def _euler(a, n, wx, wy, t, pres, sound):
    """Euler flux along axis ``a``, conservative state and max signal speed of a primitive state with pressure
    factor ``pres`` = p* and squared signal-speed factor ``sound`` (1 and 1 dilute, :mod:`.transport`)."""
    fn, fmx, fmy, fe = eq.flux(a, n, wx, wy, t, pres, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    wa = wx if a == 0 else wy
    return fn, fmx, fmy, fe, n, n * wx, n * wy, 0.5 * n * (t + wx * wx + wy * wy), abs(wa) + math.sqrt(t * sound)


@njit(cache=True)
def rusanov(a, nl, wxl, wyl, tl, pl, gl, nr, wxr, wyr, tr, pr, gr):
    """Rusanov flux of the Euler part between the left and right primitive states (with their ``pres`` and
    ``sound`` factors, :func:`_euler`)."""
    f0l, f1l, f2l, f3l, u0l, u1l, u2l, u3l, sl = _euler(a, nl, wxl, wyl, tl, pl, gl)
    f0r, f1r, f2r, f3r, u0r, u1r, u2r, u3r, sr = _euler(a, nr, wxr, wyr, tr, pr, gr)
    s = max(sl, sr)
    return (0.5 * (f0l + f0r - s * (u0r - u0l)), 0.5 * (f1l + f1r - s * (u1r - u1l)),
            0.5 * (f2l + f2r - s * (u2r - u2l)), 0.5 * (f3l + f3r - s * (u3r - u3l)))


@njit(cache=True)
def _face_flux(prim, slopes, coef, a, i, j, dx, dy):
    """Fluxes through the face between cell (i, j) and its upper neighbour along axis ``a``."""
    nx, ny = prim.shape[1], prim.shape[2]
    k, l = ((i + 1) % nx, j) if a == 0 else (i, (j + 1) % ny)

    def left(f):
        return prim[f, i, j] + 0.5 * slopes[a, f, i, j]

    def right(f):
        return prim[f, k, l] - 0.5 * slopes[a, f, k, l]

    def mean(f, arr):
        return 0.5 * (arr[f, i, j] + arr[f, k, l])

    fn, fmx, fmy, fe = rusanov(a, left(0), left(1), left(2), left(3), 1.0, 1.0,
                               right(0), right(1), right(2), right(3), 1.0, 1.0)
    dwxx, dwxy, dwyx, dwyy, dta, dna = fd.face_derivatives(prim, a, i, j, dx, dy)
    # dissipative part: eq.flux at N = T~ = 0 keeps only the stress, heat and Dufour terms
    _, gmx, gmy, ge = eq.flux(a, 0.0, mean(1, prim), mean(2, prim), 0.0, 1.0, mean(0, coef), 0.0, mean(1, coef),
                              mean(2, coef), dwxx, dwxy, dwyx, dwyy, dta, dna)
    return fn, fmx + gmx, fmy + gmy, fe + ge


@njit(cache=True)
def rhs(u, out, dx, dy, d_h, zeta_h, kd):
    """Fill ``out`` with du/ds; return ``(status, flat index of first bad cell)``."""
    _, nx, ny = u.shape
    prim = np.empty((4, nx, ny))
    coef = np.empty((eq.N_COEF, nx, ny))
    status, where = fd.cell_fields(u, d_h, kd, prim, coef)
    if status != eq.OK:
        return status, where
    slopes = np.empty((2, 4, nx, ny))
    limited_slopes(prim, slopes)
    fx = np.empty((4, nx, ny))
    fy = np.empty((4, nx, ny))
    div_w = np.empty((nx, ny))
    fd.central_divergence(prim, dx, dy, div_w)
    for i in range(nx):
        for j in range(ny):
            fx[0, i, j], fx[1, i, j], fx[2, i, j], fx[3, i, j] = _face_flux(prim, slopes, coef, 0, i, j, dx, dy)
            fy[0, i, j], fy[1, i, j], fy[2, i, j], fy[3, i, j] = _face_flux(prim, slopes, coef, 1, i, j, dx, dy)
    fd.flux_divergence(fx, fy, dx, dy, out)
    eq.add_sources(u, coef, div_w, zeta_h, out)
    return eq.OK, -1


@register
class FiniteVolume(Discretisation):
    """The scheme of this module on ``grid`` (arguments: :class:`~confgas.pde.schemes.Discretisation`)."""

    name = "fv"
    linearised = False

    def rate(self, u, out, d_h, zeta_h):
        dx, dy = self.grid.discretization
        return rhs(u, out, dx, dy, d_h, zeta_h, self.kd)
