"""Fourier pseudo-spectral discretisation on a periodic Cartesian grid, with 2/3 dealiasing.

Gradients of the primitive fields are exact spectral derivatives (Nyquist modes dropped); the
fluxes (:func:`confgas.pde.equations.flux`) and sources are formed at the nodes, and the
right-hand side ``-div F + S`` is assembled in Fourier space and truncated to
``|k_a| < (2/3) k_Nyquist`` on each axis.  The k = 0 component of the divergence vanishes
exactly, so sum(N) is conserved to round-off and sum(M) follows the homogeneous factor.
"""

import numpy as np
import scipy.fft as sfft
from numba import njit

from . import equations as eq


def wavenumbers(grid):
    """(kx, ky) on the rfft2 layout, shapes (nx, 1) and (1, ny//2 + 1)."""
    (nx, ny), (dx, dy) = grid.shape, grid.discretization
    kx = 2 * np.pi * np.fft.fftfreq(nx, d=dx)[:, None]
    ky = 2 * np.pi * np.fft.rfftfreq(ny, d=dy)[None, :]
    return kx, ky


def dealias_mask(grid):
    """1 where |k_a| < (2/3) k_Nyquist,a on both axes, else 0 (rfft2 layout)."""
    dx, dy = grid.discretization
    kx, ky = wavenumbers(grid)
    keep = (np.abs(kx) < (2 / 3) * np.pi / dx) & (np.abs(ky) < (2 / 3) * np.pi / dy)
    return keep.astype(float)


def symbols(grid):
    """Fourier symbols (gx, gy, lap) of the spectral derivatives (rfft2 layout); the first
    derivative of a Nyquist mode is set to zero."""
    (nx, ny) = grid.shape
    kx, ky = wavenumbers(grid)
    kx_d, ky_d = kx.copy(), ky.copy()
    if nx % 2 == 0:
        kx_d[nx // 2] = 0.0
    if ny % 2 == 0:
        ky_d[:, -1] = 0.0
    ones = np.ones((nx, ny // 2 + 1))
    return 1j * kx_d * ones, 1j * ky_d * ones, -(kx ** 2 + ky ** 2) * ones


@njit(cache=True)
def _nodal_fluxes(prim, grad, coef, stack):
    """Fluxes along x into stack[0:4], along y into stack[4:8], div omega into stack[8]."""
    nx, ny = prim.shape[1], prim.shape[2]
    for i in range(nx):
        for j in range(ny):
            n, wx, wy, t = prim[0, i, j], prim[1, i, j], prim[2, i, j], prim[3, i, j]
            visc, cond, duf = coef[0, i, j], coef[1, i, j], coef[2, i, j]
            dwxx, dwxy = grad[0, 1, i, j], grad[1, 1, i, j]
            dwyx, dwyy = grad[0, 2, i, j], grad[1, 2, i, j]
            stack[0, i, j], stack[1, i, j], stack[2, i, j], stack[3, i, j] = eq.flux(
                0, n, wx, wy, t, visc, cond, duf, dwxx, dwxy, dwyx, dwyy, grad[0, 3, i, j], grad[0, 0, i, j])
            stack[4, i, j], stack[5, i, j], stack[6, i, j], stack[7, i, j] = eq.flux(
                1, n, wx, wy, t, visc, cond, duf, dwxx, dwxy, dwyx, dwyy, grad[1, 3, i, j], grad[1, 0, i, j])
            stack[8, i, j] = dwxx + dwyy


class SpectralRHS:
    """Right-hand side du/ds of EQ §7 with spectral derivatives on ``grid``."""

    def __init__(self, grid):
        self.shape = tuple(grid.shape)
        self.gx, self.gy, _ = symbols(grid)
        self.mask = dealias_mask(grid)

    def fft(self, f):
        return sfft.rfft2(f, axes=(-2, -1))

    def ifft(self, f_hat):
        return sfft.irfft2(f_hat, s=self.shape, axes=(-2, -1))

    def __call__(self, u, out, d_h, zeta_h, kd):
        """Fill ``out`` with du/ds; return ``(status, flat index of first bad cell)``."""
        nx, ny = self.shape
        prim = np.empty((4, nx, ny))
        status, where = eq.primitives(u, prim)
        if status != eq.OK:
            return status, where
        coef = np.empty((eq.N_COEF, nx, ny))
        status, where = eq.local_coefficients(prim, d_h, kd, coef)
        if status != eq.OK:
            return status, where
        p_hat = self.fft(prim)
        grad = self.ifft(np.stack([self.gx * p_hat, self.gy * p_hat]))
        stack = np.empty((9, nx, ny))
        _nodal_fluxes(prim, grad, coef, stack)
        src = np.zeros((4, nx, ny))
        eq.add_sources(u, coef, stack[8], zeta_h, src)
        f_hat = self.fft(np.concatenate([stack[:8], src]))
        out[...] = self.ifft(self.mask * (f_hat[8:] - self.gx * f_hat[:4] - self.gy * f_hat[4:8]))
        return eq.OK, -1

    def project(self, u):
        """Band-limit ``u`` to the dealiased modes (so a spectral run starts consistently)."""
        return self.ifft(self.mask * self.fft(u))
