"""Initial states: homogeneous state plus Fourier modes, smooth random fields, or given arrays.

All take the scaled primitive fields of seed (2.12)–(2.14) — ``rho = n/n_H - 1``,
``omega = u/v0_H``, ``theta = T/T_H - 1`` — and return the conservative state
(:func:`confgas.pde.model.make_state`).
"""

import numpy as np

from ..params import check_nonnegative, check_positive
from .model import make_state
from .modes import check_wavevector, directions, plane_wave


def from_primitives(grid, rho, w_x, w_y, theta):
    """State from arrays (or scalars) rho, omega_x, omega_y, theta on ``grid``."""
    shape = tuple(grid.shape)
    rho, w_x, w_y, theta = (np.broadcast_to(np.asarray(f, dtype=float), shape) for f in (rho, w_x, w_y, theta))
    for name, f in (("rho", rho), ("w_x", w_x), ("w_y", w_y), ("theta", theta)):
        if not np.all(np.isfinite(f)):
            raise ValueError(f"{name} has non-finite values; the fields must be finite")
    n, t = 1.0 + rho, 1.0 + theta
    if np.any(n <= 0) or np.any(t <= 0):
        raise ValueError("rho and theta must be > -1 everywhere (positive density and temperature)")
    e = 0.5 * n * (t + w_x ** 2 + w_y ** 2)
    return make_state(grid, n, np.array([n * w_x, n * w_y]), e)


def modes_fields(grid, modes):
    """Primitive fields of a sum of modes, each a dict with ``k`` ((kx, ky) or kx) and any of
    the complex amplitudes ``rho``, ``w_par``, ``w_perp``, ``theta`` (convention of
    :mod:`confgas.pde.modes`)."""
    rho, wx, wy, theta = (np.zeros(grid.shape) for _ in range(4))
    for mode in modes:
        unknown = set(mode) - {"k", "rho", "w_par", "w_perp", "theta"}
        if unknown:
            raise ValueError(f"unknown mode keys {sorted(unknown)}; allowed: k, rho, w_par, w_perp, theta")
        k = check_wavevector(grid, mode["k"])
        par, perp = directions(k)
        rho += plane_wave(grid, k, complex(mode.get("rho", 0)))
        theta += plane_wave(grid, k, complex(mode.get("theta", 0)))
        w_par = plane_wave(grid, k, complex(mode.get("w_par", 0)))
        w_perp = plane_wave(grid, k, complex(mode.get("w_perp", 0)))
        wx += par[0] * w_par + perp[0] * w_perp
        wy += par[1] * w_par + perp[1] * w_perp
    return rho, wx, wy, theta


def with_modes(grid, modes):
    """Homogeneous state plus the Fourier ``modes`` (see :func:`modes_fields`)."""
    return from_primitives(grid, *modes_fields(grid, modes))


def random_primitives(grid, amplitude, k_max, seed):
    """Smooth random (rho, omega_x, omega_y, theta): independent Gaussian Fourier coefficients on
    ``0 < |k| <= k_max`` for each field, scaled to rms ``amplitude``; reproducible by ``seed``."""
    amplitude = float(check_nonnegative("amplitude", amplitude))
    k_max = float(check_positive("k_max", k_max))
    rng = np.random.default_rng(seed)
    (nx, ny), (dx, dy) = grid.shape, grid.discretization
    kx = 2 * np.pi * np.fft.fftfreq(nx, d=dx)[:, None]
    ky = 2 * np.pi * np.fft.fftfreq(ny, d=dy)[None, :]
    kk = np.hypot(kx, ky)
    band = (kk > 0) & (kk <= k_max)
    if not band.any():
        raise ValueError(f"k_max = {k_max!r} is below the smallest wavenumber {2 * np.pi / max(nx * dx, ny * dy):.6g}")
    fields = []
    for _ in range(4):
        c = (rng.standard_normal(grid.shape) + 1j * rng.standard_normal(grid.shape)) * band
        f = np.fft.ifft2(c).real
        fields.append(amplitude * f / np.sqrt(np.mean(f ** 2)))
    return fields


def random_fields(grid, amplitude, k_max, seed):
    """Homogeneous state plus :func:`random_primitives`."""
    return from_primitives(grid, *random_primitives(grid, amplitude, k_max, seed))
