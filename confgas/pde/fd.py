"""Conservative second-order finite-volume discretisation (scheme ``"fd"``) on a periodic grid:
compact stencils for the normal face derivatives and Rhie–Chow pressure–velocity coupling.

Fluxes (:func:`confgas.pde.equations.flux`) are evaluated at cell faces from the arithmetic
means of the two neighbouring cells (fields and transport prefactors); derivatives normal to a
face are compact two-point differences (so the viscous and conductive terms damp the velocity
and temperature checkerboards), tangential ones are means of the central differences of the two
cells.

Pressure–velocity coupling (Rhie–Chow type).  With face means alone the pressure gradient felt
by the momentum equation is the wide central stencil, blind to a pressure checkerboard, which is
then a neutral mode (and nonlinear aliasing feeds it).  So the face velocity that advects N, M
and E is corrected to

    omega_f = mean(omega) - c_f [(p_R - p_L)/h - (G_L + G_R)/2]
            = mean(omega) + c_f (p_RR - 3 p_R + 3 p_L - p_LL)/(4 h)

(p = N T~/2, G the cells' central gradients of p, c_f = BETA h/(N_f sqrt(T~_f)): a time h/(sound
speed) per unit density, the sound speed being sqrt(T~) up to O(zeta_1)).  The bracket is
-(h^2/4) d^3 p + O(h^4), so the correction is O(c_f h^2) = O(h^3): the scheme stays second
order, and conservative (still a difference of face fluxes).  It moves mass with its momentum
and energy, so linearised it adds only ``pc (rho + theta)/2`` to d rho/ds (the temperature
equation is unchanged), with ``pc = -sum_a (4 BETA/h_a) sin^4(k_a h_a/2)``: a pressure
checkerboard at k_a h_a = pi starts decaying at the rate 2 BETA/h per such axis, and no
checkerboard is neutral any more.

The update is the difference of face fluxes, so sum(N) is conserved to round-off and sum(M)
changes only by the homogeneous factor (zeta*_H/2) sum(M).  Linearised about the homogeneous
state, the scheme's Fourier symbols are exactly ``grad -> i sin(k h)/h``, ``laplacian ->
-(2/h)^2 sin^2(k h/2)`` per axis and ``pc`` (:func:`symbols`), which the IMEX solver uses for
its implicit part.
"""

import math

import numpy as np
from numba import njit

from . import equations as eq
from . import transport
from .schemes import Discretisation, register

BETA = 0.5   # Rhie–Chow coefficient: c_f = BETA h/(N_f sqrt(T~_f)) (see the module docstring)


@njit(cache=True)
def face_derivatives(prim, a, i, j, dx, dy):
    """Compact derivatives at the face between cell (i, j) and its upper neighbour along axis
    ``a``: ``(dwxx, dwxy, dwyx, dwyy, dT/dx_a, dN/dx_a)`` (``dwxy`` = d omega_x/dy); two-point
    differences normal to the face, means of the two cells' central differences along it."""
    nx, ny = prim.shape[1], prim.shape[2]
    di, dj = (1, 0) if a == 0 else (0, 1)          # normal step
    ti, tj = dj, di                                # tangential step
    h_n, h_t = (dx, dy) if a == 0 else (dy, dx)
    k, l = (i + di) % nx, (j + dj) % ny
    im, jm, ip, jp = (i - ti) % nx, (j - tj) % ny, (i + ti) % nx, (j + tj) % ny
    km, lm, kp, lp = (k - ti) % nx, (l - tj) % ny, (k + ti) % nx, (l + tj) % ny

    def normal(f):
        return (prim[f, k, l] - prim[f, i, j]) / h_n

    def tangential(f):
        return (prim[f, ip, jp] - prim[f, im, jm] + prim[f, kp, lp] - prim[f, km, lm]) / (4 * h_t)

    if a == 0:
        dwxx, dwyx, dwxy, dwyy = normal(1), normal(2), tangential(1), tangential(2)
    else:
        dwxy, dwyy, dwxx, dwyx = normal(1), normal(2), tangential(1), tangential(2)
    return dwxx, dwxy, dwyx, dwyy, normal(3), normal(0)


@njit(cache=True)
def _face_flux(prim, coef, a, i, j, dx, dy):
    """Fluxes through the face between cell (i, j) and its upper neighbour along axis ``a``."""
    nx, ny = prim.shape[1], prim.shape[2]
    di, dj = (1, 0) if a == 0 else (0, 1)          # normal step
    k, l = (i + di) % nx, (j + dj) % ny

    def mean(f):
        return 0.5 * (prim[f, i, j] + prim[f, k, l])

    def pressure(p, q):
        return 0.5 * prim[0, p, q] * prim[3, p, q]

    dwxx, dwxy, dwyx, dwyy, dta, dna = face_derivatives(prim, a, i, j, dx, dy)
    n, wx, wy, t = mean(0), mean(1), mean(2), mean(3)
    fn, fmx, fmy, fe = eq.flux(a, n, wx, wy, t, 1.0, 0.5 * (coef[0, i, j] + coef[0, k, l]), 0.0,
                               0.5 * (coef[1, i, j] + coef[1, k, l]), 0.5 * (coef[2, i, j] + coef[2, k, l]),
                               dwxx, dwxy, dwyx, dwyy, dta, dna)
    # Rhie–Chow: the extra mass flux n (omega_f - mean omega), carrying its momentum and energy
    fc = BETA / (4 * math.sqrt(t)) * (pressure((k + di) % nx, (l + dj) % ny) - 3 * pressure(k, l)
                                      + 3 * pressure(i, j) - pressure((i - di) % nx, (j - dj) % ny))
    return fn + fc, fmx + fc * wx, fmy + fc * wy, fe + fc * 0.5 * (t + wx * wx + wy * wy)


@njit(cache=True)
def central_divergence(prim, dx, dy, div_w):
    """div omega per cell from central differences (for the zeta_1 source)."""
    nx, ny = prim.shape[1], prim.shape[2]
    for i in range(nx):
        for j in range(ny):
            div_w[i, j] = ((prim[1, (i + 1) % nx, j] - prim[1, (i - 1) % nx, j]) / (2 * dx)
                           + (prim[2, i, (j + 1) % ny] - prim[2, i, (j - 1) % ny]) / (2 * dy))


@njit(cache=True)
def flux_divergence(fx, fy, dx, dy, out):
    """``out = -div F`` from the face fluxes (``fx[:, i, j]``: face i+1/2, ``fy``: face j+1/2)."""
    nf, nx, ny = fx.shape
    for f in range(nf):
        for i in range(nx):
            im = (i - 1) % nx
            for j in range(ny):
                jm = (j - 1) % ny
                out[f, i, j] = -((fx[f, i, j] - fx[f, im, j]) / dx + (fy[f, i, j] - fy[f, i, jm]) / dy)


@njit(cache=True)
def cell_fields(u, d_h, kd, prim, coef):
    """Primitive fields and transport prefactors per cell (:func:`confgas.pde.equations.primitives`,
    :func:`~confgas.pde.transport.local_coefficients`); returns their ``(status, first bad cell)``."""
    status, where = eq.primitives(u, prim)
    if status != eq.OK:
        return status, where
    return transport.local_coefficients(prim, d_h, kd, coef)


@njit(cache=True)
def rhs(u, out, dx, dy, d_h, zeta_h, kd):
    """Fill ``out`` with du/ds; return ``(status, flat index of first bad cell)``."""
    _, nx, ny = u.shape
    prim = np.empty((4, nx, ny))
    coef = np.empty((eq.N_COEF, nx, ny))
    status, where = cell_fields(u, d_h, kd, prim, coef)
    if status != eq.OK:
        return status, where
    fx = np.empty((4, nx, ny))
    fy = np.empty((4, nx, ny))
    div_w = np.empty((nx, ny))
    central_divergence(prim, dx, dy, div_w)
    for i in range(nx):
        for j in range(ny):
            fx[0, i, j], fx[1, i, j], fx[2, i, j], fx[3, i, j] = _face_flux(prim, coef, 0, i, j, dx, dy)
            fy[0, i, j], fy[1, i, j], fy[2, i, j], fy[3, i, j] = _face_flux(prim, coef, 1, i, j, dx, dy)
    flux_divergence(fx, fy, dx, dy, out)
    eq.add_sources(u, coef, div_w, zeta_h, out)
    return eq.OK, -1


def symbols(grid):
    """Fourier symbols (gx, gy, lap, pc) of the linearised scheme on the rfft2 wavevector grid;
    ``pc`` is the Rhie–Chow term, d rho/ds += pc (rho + theta)/2 (module docstring)."""
    (nx, ny), (dx, dy) = grid.shape, grid.discretization
    kx = 2 * np.pi * np.fft.fftfreq(nx, d=dx)[:, None]
    ky = 2 * np.pi * np.fft.rfftfreq(ny, d=dy)[None, :]
    gx = 1j * np.sin(kx * dx) / dx + 0 * ky
    gy = 1j * np.sin(ky * dy) / dy + 0 * kx
    lap = -(2 / dx * np.sin(kx * dx / 2)) ** 2 - (2 / dy * np.sin(ky * dy / 2)) ** 2
    pc = -4 * BETA * (np.sin(kx * dx / 2) ** 4 / dx + np.sin(ky * dy / 2) ** 4 / dy)
    return gx, gy, lap, pc


@register
class FiniteDifference(Discretisation):
    """The scheme of this module on ``grid`` (arguments: :class:`~confgas.pde.schemes.Discretisation`)."""

    name = "fd"

    def rate(self, u, out, d_h, zeta_h):
        dx, dy = self.grid.discretization
        return rhs(u, out, dx, dy, d_h, zeta_h, self.kd)

    def symbols(self):
        return symbols(self.grid)
