"""Conservative second-order finite-volume discretisation on a periodic Cartesian grid.

Fluxes (:func:`confgas.pde.equations.flux`) are evaluated at cell faces from the arithmetic
means of the two neighbouring cells (fields and transport prefactors); derivatives normal to a
face are compact two-point differences (so the viscous and conductive terms damp the
checkerboard mode), tangential ones are means of the central differences of the two cells.
The update is the difference of face fluxes, so sum(N) is conserved to round-off and sum(M)
changes only by the homogeneous factor (zeta*_H/2) sum(M).

Linearised about the homogeneous state, the scheme's Fourier symbols are exactly
``grad -> i sin(k h)/h`` and ``laplacian -> -(2/h)^2 sin^2(k h/2)`` per axis
(:func:`symbols`), which the IMEX solver uses for its implicit part.
"""

import numpy as np
from numba import njit

from . import equations as eq


@njit(cache=True)
def _face_means(prim, coef, i, j, k, l):
    """Means over cells (i, j) and (k, l) of N, omega, T~ and the transport prefactors."""
    return (0.5 * (prim[0, i, j] + prim[0, k, l]), 0.5 * (prim[1, i, j] + prim[1, k, l]),
            0.5 * (prim[2, i, j] + prim[2, k, l]), 0.5 * (prim[3, i, j] + prim[3, k, l]),
            0.5 * (coef[0, i, j] + coef[0, k, l]), 0.5 * (coef[1, i, j] + coef[1, k, l]),
            0.5 * (coef[2, i, j] + coef[2, k, l]))


@njit(cache=True)
def rhs(u, out, dx, dy, d_h, zeta_h, kd):
    """Fill ``out`` with du/ds; return ``(status, flat index of first bad cell)``."""
    nf, nx, ny = u.shape
    prim = np.empty((4, nx, ny))
    coef = np.empty((eq.N_COEF, nx, ny))
    status, where = eq.primitives(u, prim)
    if status != eq.OK:
        return status, where
    status, where = eq.local_coefficients(prim, d_h, kd, coef)
    if status != eq.OK:
        return status, where
    fx = np.empty((4, nx, ny))
    fy = np.empty((4, nx, ny))
    div_w = np.empty((nx, ny))
    for i in range(nx):
        ip, im = (i + 1) % nx, (i - 1) % nx
        for j in range(ny):
            jp, jm = (j + 1) % ny, (j - 1) % ny
            div_w[i, j] = ((prim[1, ip, j] - prim[1, im, j]) / (2 * dx)
                           + (prim[2, i, jp] - prim[2, i, jm]) / (2 * dy))
            # x-face (i+1/2, j)
            n, wx, wy, t, visc, cond, duf = _face_means(prim, coef, i, j, ip, j)
            dwxx = (prim[1, ip, j] - prim[1, i, j]) / dx
            dwyx = (prim[2, ip, j] - prim[2, i, j]) / dx
            dwxy = (prim[1, i, jp] - prim[1, i, jm] + prim[1, ip, jp] - prim[1, ip, jm]) / (4 * dy)
            dwyy = (prim[2, i, jp] - prim[2, i, jm] + prim[2, ip, jp] - prim[2, ip, jm]) / (4 * dy)
            dt = (prim[3, ip, j] - prim[3, i, j]) / dx
            dn = (prim[0, ip, j] - prim[0, i, j]) / dx
            fx[0, i, j], fx[1, i, j], fx[2, i, j], fx[3, i, j] = eq.flux(
                0, n, wx, wy, t, visc, cond, duf, dwxx, dwxy, dwyx, dwyy, dt, dn)
            # y-face (i, j+1/2)
            n, wx, wy, t, visc, cond, duf = _face_means(prim, coef, i, j, i, jp)
            dwxy = (prim[1, i, jp] - prim[1, i, j]) / dy
            dwyy = (prim[2, i, jp] - prim[2, i, j]) / dy
            dwxx = (prim[1, ip, j] - prim[1, im, j] + prim[1, ip, jp] - prim[1, im, jp]) / (4 * dx)
            dwyx = (prim[2, ip, j] - prim[2, im, j] + prim[2, ip, jp] - prim[2, im, jp]) / (4 * dx)
            dt = (prim[3, i, jp] - prim[3, i, j]) / dy
            dn = (prim[0, i, jp] - prim[0, i, j]) / dy
            fy[0, i, j], fy[1, i, j], fy[2, i, j], fy[3, i, j] = eq.flux(
                1, n, wx, wy, t, visc, cond, duf, dwxx, dwxy, dwyx, dwyy, dt, dn)
    for f in range(4):
        for i in range(nx):
            im = (i - 1) % nx
            for j in range(ny):
                jm = (j - 1) % ny
                out[f, i, j] = -((fx[f, i, j] - fx[f, im, j]) / dx + (fy[f, i, j] - fy[f, i, jm]) / dy)
    eq.add_sources(u, coef, div_w, zeta_h, out)
    return eq.OK, -1


def symbols(grid):
    """Fourier symbols (gx, gy, lap) of the linearised scheme on the rfft2 wavevector grid."""
    (nx, ny), (dx, dy) = grid.shape, grid.discretization
    kx = 2 * np.pi * np.fft.fftfreq(nx, d=dx)[:, None]
    ky = 2 * np.pi * np.fft.rfftfreq(ny, d=dy)[None, :]
    gx = 1j * np.sin(kx * dx) / dx + 0 * ky
    gy = 1j * np.sin(ky * dy) / dy + 0 * kx
    lap = -(2 / dx * np.sin(kx * dx / 2)) ** 2 - (2 / dy * np.sin(ky * dy / 2)) ** 2
    return gx, gy, lap
