"""Peer of ``bench_pde.py``: a plain scipy DOP853 + numpy FFT pseudo-spectral solve of the same equations.

No compiled kernels and no IMEX: the right-hand side is the whole-array numpy reference
:func:`confgas.pde.equations.rhs_reference` (the reduced equations written out, transport
coefficients from :class:`confgas.theory.TransportTable`) with spectral derivatives and the 2/3
rule, integrated by ``scipy.integrate.solve_ivp(method="DOP853")`` with the same absolute
tolerance on the O(1) fields.  It is what a physicist would write in an afternoon.

    from peer_spectral import solve
    u_end, seconds, evaluations = solve(alpha, delta_star0, u0, box, t_end, atol)
"""

import time

import numpy as np
import scipy.fft as sfft
from scipy.integrate import solve_ivp

from confgas.pde.equations import rhs_reference
from confgas.pde.reference import Reference
from confgas.theory import TransportTable


def solve(alpha, delta_star0, u0, box, t_end, atol):
    """Evolve the conservative state ``u0`` (4, nx, ny) on a periodic box to ``t_end``; returns
    ``(u(t_end), wall seconds of the integration, right-hand-side evaluations)``."""
    nx, ny = u0.shape[1:]
    kx = 2 * np.pi * np.fft.fftfreq(nx, d=box[0] / nx)[:, None]
    ky = 2 * np.pi * np.fft.rfftfreq(ny, d=box[1] / ny)[None, :]
    gx = 1j * np.where(np.arange(nx)[:, None] == nx // 2, 0.0, kx)
    gy = 1j * np.where(np.arange(ny // 2 + 1)[None, :] == ny // 2, 0.0, ky)
    keep = (np.abs(kx) < (2 / 3) * np.pi * nx / box[0]) & (np.abs(ky) < (2 / 3) * np.pi * ny / box[1])
    table = TransportTable(alpha, delta_range=(0.0, 2.0))
    ref = Reference(table, delta_star0, t_end + 1.0)

    def grad(f):
        f_hat = sfft.rfft2(f)
        return sfft.irfft2(gx * f_hat, s=(nx, ny)), sfft.irfft2(gy * f_hat, s=(nx, ny))

    def rhs(t, y):
        u = y.reshape(4, nx, ny)
        temperature = 2 * u[3] / u[0] - (u[1] ** 2 + u[2] ** 2) / u[0] ** 2
        if not (np.all(u[0] > 0) and np.all(temperature > 0)):
            return np.full_like(y, 1e100)   # an unphysical trial stage: make DOP853 reject the step
        out = rhs_reference(u, grad, ref.delta_star(t), table)
        return sfft.irfft2(keep * sfft.rfft2(out), s=(nx, ny)).ravel()

    t0 = time.perf_counter()
    sol = solve_ivp(rhs, (0.0, t_end), u0.ravel(), method="DOP853", rtol=1e-13, atol=atol)
    seconds = time.perf_counter() - t0
    if not sol.success:
        raise RuntimeError(f"peer solver failed: {sol.message}")
    return sol.y[:, -1].reshape(4, nx, ny), seconds, sol.nfev
