"""Fourier modes of the scaled fields: the one mode definition the PDE output uses.

Convention (consistent with seed (2.17), ``exp(-i k.l)``): a mode of complex amplitude ``A`` at a
lattice wavevector ``k != 0`` is the real field ``f(l) = Re(A exp(i k.l))``, and
:func:`mode_amplitude` returns ``A = (2/|box|) sum_cells f exp(-i k.l) dA`` — exactly the inverse
on the grid (discrete orthogonality), and ``A = 2 f~_k/|box|`` with the transform (2.17).  Since
(2.18)–(2.20) are linear, ``A(s)`` obeys them like ``f~_k(s)``.  At ``k = 0`` the amplitude is the
mean.  Positions are the cell centres of the py-pde grid.

Fields: ``rho = N - 1``, ``theta = T~ - 1`` and the velocity ``omega`` split along the wavevector,
``w_par = omega.k^``, ``w_perp = omega.(z^ x k^)`` (k^ = x^ for k = 0), as in (2.26)–(2.27).
"""

import numpy as np

from ..theory.linear import MODE_FIELDS, directions  # noqa: F401 (re-exported: the PDE's mode API)


def check_wavevector(grid, k):
    """Return ``k`` as a float pair; ValueError unless it is a lattice vector below Nyquist."""
    k = np.asarray(k, dtype=float).reshape(-1)
    if k.size == 1:
        k = np.array([k[0], 0.0])
    if k.size != 2:
        raise ValueError(f"wavevector k = {k!r} must be a number (along x) or a pair (kx, ky)")
    for a, name in enumerate("xy"):
        length, n = grid.axes_bounds[a][1] - grid.axes_bounds[a][0], grid.shape[a]
        m = k[a] * length / (2 * np.pi)
        if abs(m - round(m)) > 1e-9 * max(1.0, abs(m)):
            raise ValueError(f"k_{name} = {k[a]!r} is not a multiple of 2 pi/L_{name} = {2 * np.pi / length:.6g}")
        if abs(round(m)) >= n / 2:
            raise ValueError(f"k_{name} = {k[a]!r} must be below the Nyquist wavenumber {np.pi * n / length:.6g}")
    return k


def plane_wave(grid, k, amplitude):
    """Real field ``Re(amplitude exp(i k.l))`` on the cell centres."""
    x, y = np.moveaxis(grid.cell_coords, -1, 0)
    return np.real(amplitude * np.exp(1j * (k[0] * x + k[1] * y)))


def mode_amplitude(field, grid, k):
    """Complex amplitude ``A`` of ``field`` at wavevector ``k`` (inverse of :func:`plane_wave`)."""
    k = check_wavevector(grid, k)
    x, y = np.moveaxis(grid.cell_coords, -1, 0)
    factor = 1.0 if not np.any(k) else 2.0
    return factor * np.mean(field * np.exp(-1j * (k[0] * x + k[1] * y)))


def primitive_fields(u):
    """(rho, omega_x, omega_y, theta) of the conservative state array ``u`` (4, nx, ny)."""
    n = u[0]
    wx, wy = u[1] / n, u[2] / n
    return n - 1.0, wx, wy, 2 * u[3] / n - wx ** 2 - wy ** 2 - 1.0


def mode_amplitudes(u, grid, wavevectors):
    """Array (len(wavevectors), 4) of complex amplitudes of ``MODE_FIELDS`` of state ``u``: the
    amplitudes of :func:`mode_amplitude` read off one FFT of the primitive fields (lattice
    wavevectors; the phase ``exp(-i k.l_0)`` moves the transform's origin to the first cell centre
    ``l_0``), so many wavevectors cost what one does."""
    fields = np.array(primitive_fields(u))
    spectrum = np.fft.fft2(fields) / fields[0].size
    l0 = grid.cell_coords[0, 0]
    lengths = [b[1] - b[0] for b in grid.axes_bounds]
    out = np.empty((len(wavevectors), 4), dtype=complex)
    for i, k in enumerate(wavevectors):
        k = check_wavevector(grid, k)
        m = [round(float(k[a]) * lengths[a] / (2 * np.pi)) % grid.shape[a] for a in range(2)]
        factor = (1.0 if not np.any(k) else 2.0) * np.exp(-1j * float(k @ l0))
        rho, wx, wy, theta = factor * spectrum[:, m[0], m[1]]
        par, perp = directions(k)
        out[i] = [rho, par[0] * wx + par[1] * wy, perp[0] * wx + perp[1] * wy, theta]
    return out
