"""Fourier pseudo-spectral discretisation on a periodic Cartesian grid, with 2/3 dealiasing.

The state is band-limited, so the spectral derivatives of N, M and E are exact (Nyquist modes dropped); the
gradients of the primitives omega = M/N and T~ = 2E/N - |omega|^2 follow from them at the nodes by the chain rule
(:func:`primitive_gradient`), the exact derivatives of the primitives of the band-limited state.  (A state given
to :meth:`Spectral.rate`, py-pde's entry, need not be band-limited: its whole spectrum is taken, and the gradients
are those of the interpolant of N, M, E.)  The spectral derivatives of the nodal primitives would differ from these
by the aliasing of the primitives' spectra, which are not band-limited.  The fluxes
(:func:`confgas.pde.equations.flux`) and the energy sink are formed at the nodes, and the right-hand side
``-div F + S`` is assembled in Fourier space and truncated to ``|k_a| < (2/3) k_Nyquist`` on each axis.  The k = 0
component of the divergence vanishes exactly, so sum(N) is conserved to round-off and sum(M) follows the
homogeneous factor.

One evaluation from the state's spectrum (:meth:`Spectral.rate_hat`, what the IMEX solver calls) takes 14 real
transforms of one field: 8 inverse (the gradients of N, M_x, M_y, E, from the state's spectrum) and 6 forward (the
symmetric momentum flux, the energy flux and sink; the mass flux is M itself, and the rescaling terms are linear in
the state's spectrum).  The physical-space interface :meth:`Spectral.rate` adds the 4 forward transforms of the
state and the 4 inverse ones of the rate.  The pointwise work runs in three fused Numba passes over preallocated
arrays.
"""

import numpy as np
from numba import njit

from . import equations as eq
from . import noise
from .schemes import Discretisation, register
from .transforms import field_stack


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
def _gradient_spectra(du_hat, ikx, iky, band, g):
    """g[a, f] = i k_a times the spectrum of the state's field f on the first ``band`` k_y columns, zero beyond."""
    for i in range(g.shape[2]):
        a = ikx[i]
        for j in range(g.shape[3]):
            b = iky[j]
            for f in range(4):
                v = du_hat[f, i, j] if j < band else 0.0
                g[0, f, i, j], g[1, f, i, j] = a * v, b * v


@njit(cache=True)
def primitive_gradient(n, wx, wy, t, dn, dmx, dmy, de):
    """Derivatives (d omega_x, d omega_y, d T~) along one axis at a node with primitives (N, omega_x, omega_y, T~)
    from those of the state, (dN, dM_x, dM_y, dE), by the chain rule: d omega = (dM - omega dN)/N and
    dT~ = (2 dE - (T~ + |omega|^2) dN)/N - 2 omega.d omega."""
    r = 1.0 / n
    dwx, dwy = (dmx - wx * dn) * r, (dmy - wy * dn) * r
    return dwx, dwy, (2.0 * de - (t + wx * wx + wy * wy) * dn) * r - 2.0 * (wx * dwx + wy * dwy)


@njit(cache=True)
def _nodal_fluxes(prim, grad, coef, flux):
    """flux = (Pi_xx, Pi_xy, Pi_yy, Q_x, Q_y, S) per node: momentum and energy fluxes
    (:func:`~confgas.pde.equations.flux`) and the energy sink S = -(sink + z1c div omega), from ``grad[a]`` =
    d(N, M_x, M_y, E)/dx_a (:func:`primitive_gradient`)."""
    nx, ny = prim.shape[1], prim.shape[2]
    for i in range(nx):
        for j in range(ny):
            n, wx, wy, t = prim[0, i, j], prim[1, i, j], prim[2, i, j], prim[3, i, j]
            visc, cond, duf, pres, bulk = coef[0, i, j], coef[1, i, j], coef[2, i, j], coef[5, i, j], coef[6, i, j]
            dnx, dny = grad[0, 0, i, j], grad[1, 0, i, j]
            dwxx, dwyx, dtx = primitive_gradient(n, wx, wy, t, dnx, grad[0, 1, i, j], grad[0, 2, i, j],
                                                 grad[0, 3, i, j])
            dwxy, dwyy, dty = primitive_gradient(n, wx, wy, t, dny, grad[1, 1, i, j], grad[1, 2, i, j],
                                                 grad[1, 3, i, j])
            _, pxx, pxy, qx = eq.flux(0, n, wx, wy, t, pres, visc, bulk, cond, duf, dwxx, dwxy, dwyx, dwyy, dtx, dnx)
            _, _, pyy, qy = eq.flux(1, n, wx, wy, t, pres, visc, bulk, cond, duf, dwxx, dwxy, dwyx, dwyy, dty, dny)
            flux[0, i, j], flux[1, i, j], flux[2, i, j] = pxx, pxy, pyy
            flux[3, i, j], flux[4, i, j] = qx, qy
            flux[5, i, j] = -(coef[3, i, j] + coef[4, i, j] * (dwxx + dwyy))


@njit(cache=True)
def _assemble(du_hat, f_hat, ikx, iky, mask, zeta_h, e0, out):
    """Rate spectrum: -i k.F + S + the rescaling terms (zeta*_H/2) M, zeta*_H E, on the
    dealiased band; ``du_hat`` is the spectrum of u - u_H, ``e0`` that of E_H at k = 0."""
    for i in range(out.shape[1]):
        a = ikx[i]
        for j in range(out.shape[2]):
            if not mask[i, j]:
                for f in range(4):
                    out[f, i, j] = 0.0
                continue
            b = iky[j]
            e = du_hat[3, i, j] + (e0 if i == 0 and j == 0 else 0.0)
            out[0, i, j] = -(a * du_hat[1, i, j] + b * du_hat[2, i, j])
            out[1, i, j] = -(a * f_hat[0, i, j] + b * f_hat[1, i, j]) + 0.5 * zeta_h * du_hat[1, i, j]
            out[2, i, j] = -(a * f_hat[1, i, j] + b * f_hat[2, i, j]) + 0.5 * zeta_h * du_hat[2, i, j]
            out[3, i, j] = -(a * f_hat[3, i, j] + b * f_hat[4, i, j]) + f_hat[5, i, j] + zeta_h * e


@register
class Spectral(Discretisation):
    """Pseudo-spectral right-hand side (module docstring) on ``grid``; see
    :class:`~confgas.pde.schemes.Discretisation` for the arguments."""

    name = "spectral"
    band_limited = True
    fluctuating = True
    dense = True
    mode_mask = staticmethod(dealias_mask)   # the 2/3-dealiased band

    def __init__(self, grid, transport, workers=None, transforms=None):
        super().__init__(grid, transport, workers, transforms)
        nx, ny = self.shape
        self._gx, self._gy, self._lap = symbols(grid)
        self.ikx, self.iky = np.ascontiguousarray(self._gx[:, 0]), np.ascontiguousarray(self._gy[0, :])
        self._keep = self.mask > 0
        # the arrays of the nodal passes, on distinct cache sets (field_stack)
        self._prim = field_stack((4, nx, ny))
        self._coef = field_stack((eq.N_COEF, nx, ny), skew=4)
        self._grad = field_stack((2, 4, nx, ny), skew=12)
        self._flux = field_stack((6, nx, ny), skew=20)
        self._grad_hat = np.empty((2, 4, nx, ny // 2 + 1), dtype=complex)
        self._rate_hat = np.empty((4, nx, ny // 2 + 1), dtype=complex)
        self._no_deviation = np.zeros((4, nx, ny // 2 + 1), dtype=complex)

    def _local_state(self, u, d_h):
        """Primitive fields and transport prefactors of the state ``u`` into ``_prim``, ``_coef``;
        ``(status, flat index of the first bad cell)``."""
        status, where = eq.primitives(u, self._prim)
        if status != eq.OK:
            return status, where
        return self.transport.fill(self._prim, d_h, self._coef)

    def rate_hat(self, u, du_hat, d_h, zeta_h, out_hat, band=None):
        """Fill ``out_hat`` with the spectrum of du/ds from the state ``u`` and the spectrum ``du_hat`` of u - u_H,
        zero from the k_y column ``band`` on (default :attr:`band`: a state the scheme evolves); return
        ``(status, flat index of first bad cell)``."""
        status, where = self._local_state(u, d_h)
        if status != eq.OK:
            return status, where
        prim, coef = self._prim, self._coef
        band = self.band if band is None else band
        _gradient_spectra(du_hat, self.ikx, self.iky, band, self._grad_hat)
        _nodal_fluxes(prim, self.ifft(self._grad_hat, band, self._grad), coef, self._flux)
        _assemble(du_hat, self.fft(self._flux), self.ikx, self.iky, self._keep, zeta_h, self.e0, out_hat)
        return eq.OK, -1

    def stochastic_increment_hat(self, u, d_h, z, var, amp, band, out_hat):
        """Spectrum of the state's increment over one step from the stochastic fluxes
        (:func:`confgas.pde.noise.stochastic_fluxes`; ``z``, ``var``, ``amp`` as there) at the
        state ``u``: minus their spectral divergence plus the energy noise, on the modes of ``band``
        (within the dealiased one: each of them gets the noise of the continuum,
        docs/fluctuations.md#discretisation).  Returns ``(status, flat index of the first bad cell)``."""
        status, where = self._local_state(u, d_h)
        if status != eq.OK:
            return status, where
        noise.stochastic_fluxes(self._prim, self._coef, z, var, amp, self._flux)
        _assemble(self._no_deviation, self.fft(self._flux), self.ikx, self.iky, band, 0.0, 0.0, out_hat)
        return eq.OK, -1

    def rate(self, u, out, d_h, zeta_h):
        # the whole spectrum: the gradients must be those of ``u``, which need not be band-limited here
        du_hat = self.deviation_spectrum(u, whole=True)
        status, where = self.rate_hat(u, du_hat, d_h, zeta_h, self._rate_hat, du_hat.shape[-1])
        if status == eq.OK:
            out[...] = self.ifft(self._rate_hat, self.band)
        return status, where

    def symbols(self):
        return self._gx, self._gy, self._lap, np.zeros_like(self._lap)

    def project(self, u):
        return self.ifft(self.mask * self.fft(u), self.band)
