"""Spatial discretisations of the reduced equations: a registry of :class:`Discretisation` classes.

A discretisation is built for one periodic grid and the table's per-cell coefficients
(:class:`~confgas.pde.transport.LocalTransport`); it evaluates
du/ds in physical space (:meth:`~Discretisation.rate`, for py-pde's explicit solvers) and as a
spectrum (:meth:`~Discretisation.rate_hat`, for the Fourier-space IMEX solver), and declares
what it supports: ``linearised`` (it has Fourier symbols, so the IMEX solver can treat its
linearisation implicitly), ``band_limited`` (it evolves only the modes of ``mask``), ``fluctuating`` (it has
stochastic fluxes) and ``dense`` (it carries the Enskog pressure and bulk viscosity, docs/enskog.md).
Register a new one with ``@register`` on its class (see :mod:`.spectral`, :mod:`.fd`, :mod:`.fv`).
"""

import functools
import os

import numpy as np

from . import equations as eq
from . import transforms as tf


def fft_threads(value=None) -> int:
    """Threads of scipy.fft: ``value``, or if None the environment's ``CONFGAS_FFT_THREADS`` (read now, not
    at import), default 1.  One thread because sweeps run one process per core and a second FFT thread
    then only waits for a busy core: at 128^2 on the 2-core machine at load ~2.4, 2 threads made the IMEX
    stepping 2.2x slower in wall time and 1.2x in CPU time (a batched rfft2 of 6 fields: 0.10 against
    0.06 ms of CPU a field)."""
    name, raw = ("fft_threads", str(value)) if value is not None else (
        "CONFGAS_FFT_THREADS", os.environ.get("CONFGAS_FFT_THREADS", "1"))
    if not raw.isdigit() or int(raw) < 1:
        raise ValueError(f"{name} = {raw!r} must be an integer >= 1")
    return int(raw)


SCHEMES = {}                    # name -> Discretisation subclass


def register(cls):
    """Class decorator: make ``cls`` available as ``scheme=cls.name``."""
    SCHEMES[cls.name] = cls
    return cls


def fluctuating_names():
    """The registered schemes with stochastic fluxes (``fluctuating``), sorted."""
    return sorted(name for name, cls in SCHEMES.items() if cls.fluctuating)


def get(name):
    """The registered class of scheme ``name`` (ValueError naming the registered ones)."""
    if name not in SCHEMES:
        raise ValueError(f"scheme = {name!r} must be one of {sorted(SCHEMES)}")
    return SCHEMES[name]


class Discretisation:
    """du/ds of the reduced equations on ``grid`` (base class; subclasses implement
    :meth:`rate`, and :meth:`symbols` if ``linearised``).

    Args:
        grid: the periodic :class:`pde.CartesianGrid`.
        transport: the table's :class:`~confgas.pde.transport.LocalTransport`.
        workers: threads of the Fourier transforms (default: :func:`fft_threads`).
        transforms: the transform backend, a name of :data:`confgas.pde.transforms.BACKENDS` (default:
            :func:`confgas.pde.transforms.backend_name`).
    """

    name = ""
    linearised = True      # has Fourier symbols (IMEX-capable)
    band_limited = False   # evolves only the modes of ``mask``
    fluctuating = False    # has stochastic fluxes (:meth:`stochastic_increment_hat` in Fourier space, or
                           # a ``stochastic_step`` of the state: weno)
    dense = False          # takes an Enskog table (finite density); else dilute only

    def __init__(self, grid, transport, workers=None, transforms=None):
        self.grid = grid
        self.transport = transport
        self.shape = nx, ny = tuple(grid.shape)
        self.workers = fft_threads(workers)
        self.transforms = tf.make(tf.backend_name(transforms), self.shape, self.workers)
        self.e0 = 0.5 * nx * ny            # spectrum of E_H = 1/2 at k = 0
        self.mask = self.mode_mask(grid)

    @staticmethod
    def mode_mask(grid):
        """The modes (rfft2 layout) the scheme evolves on ``grid``: all of them (a band-limited scheme,
        fewer); read without building the scheme, e.g. for the band of its noise."""
        nx, ny = tuple(grid.shape)
        return np.ones((nx, ny // 2 + 1))

    @property
    def kd(self):
        """The table's ``kernel_data`` (what the compiled dilute kernels take)."""
        return self.transport.kd

    # ------------------------------------------------------------- transforms
    @functools.cached_property
    def band(self):
        """Number of leading k_y columns (rfft2 layout) that hold the modes of ``mask``."""
        return int(np.flatnonzero(self.mask.any(axis=0))[-1]) + 1

    def fft(self, f):
        """rfft2 of the fields ``f`` over the last two axes (a new array)."""
        return self.transforms.forward(f)

    def ifft(self, f_hat, band=None, out=None):
        """Inverse of :meth:`fft`, into a new array or ``out`` (in C order or
        :func:`~confgas.pde.transforms.field_stack`'s); with ``band`` the k_y columns from ``band`` on are taken as
        zero."""
        return self.transforms.inverse(f_hat, band, out)

    def deviation_spectrum(self, u, whole=False):
        """Spectrum of u - u_H, u_H = (1, 0, 0, 1/2) (for a ``band_limited`` scheme without the
        k_y columns beyond :attr:`band`, which its states do not hold, unless ``whole``: a state that need
        not be band-limited)."""
        du_hat = self.fft(u)
        du_hat[0, 0, 0] -= 2 * self.e0
        du_hat[3, 0, 0] -= self.e0
        if self.band_limited and not whole:
            du_hat[..., self.band:] = 0.0
        return du_hat

    def state(self, du_hat):
        """u = u_H + the inverse transform of ``du_hat``."""
        u = self.ifft(du_hat, self.band)
        u[0] += 1.0
        u[3] += 0.5
        return u

    # ------------------------------------------------------------- evaluation
    def rate(self, u, out, d_h, zeta_h):
        """Fill ``out`` with du/ds; return ``(status, flat index of the first bad cell)``."""
        raise NotImplementedError

    def rate_hat(self, u, du_hat, d_h, zeta_h, out_hat):
        """Fill ``out_hat`` with the spectrum of du/ds at ``u`` (``du_hat``: spectrum of u - u_H)."""
        out = np.empty_like(u)
        status, where = self.rate(u, out, d_h, zeta_h)
        if status == eq.OK:
            out_hat[...] = self.fft(out)
        return status, where

    def stochastic_increment_hat(self, u, d_h, z, var, amp, band, out_hat):
        """Spectrum of the increment over one step from the stochastic fluxes
        (:mod:`confgas.pde.noise`); only schemes with ``fluctuating``."""
        raise ValueError(f'scheme "{self.name}" has no stochastic fluxes: use scheme "spectral"')

    def symbols(self):
        """(gx, gy, lap, pc): Fourier symbols of the linearised scheme (rfft2 layout); ``pc`` is a
        pressure-coupling term in d rho/ds (:mod:`.fd`), zero where there is none."""
        raise ValueError(f'scheme "{self.name}" has no Fourier symbols (its linearisation is state dependent)')

    def project(self, u):
        """``u`` as the scheme represents it (band-limited if ``band_limited``)."""
        return u
