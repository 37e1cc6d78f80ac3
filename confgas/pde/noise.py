"""Fluctuating hydrodynamics: Landau–Lifshitz stochastic fluxes of the scaled equations
(docs/fluctuations.md).

The scaled momentum and energy equations (docs/hydrodynamics.md#scaled-conservative-equations) get
a stochastic stress ``S`` and heat flux ``q`` (``dM/ds = -div(... + S)``, ``dE/ds = -div(... + q + S.omega)``)
and optionally a non-conserved noise ``xi`` in the energy equation, Gaussian and white in space
and time, with the local-equilibrium covariances written in the seed's units
(docs/fluctuations.md#covariances):

    <S_ab S_cd'> = A_S n* T~ visc (d_ac d_bd + d_ad d_bc - d_ab d_cd) delta(x - x') delta(s - s')
    <q_a q_b'>   = A_q n* T~^2 cond d_ab delta(x - x') delta(s - s')
    <xi xi'>     = A_z n* T~ |sink| delta(x - x') delta(s - s')

``visc``, ``cond``, ``sink`` are the cells' prefactors of :mod:`.transport`; ``n* = n_H sigma^2``
sets the strength (a cell of area ``dV`` in units l^2 holds ``dV/n*`` particles), and the amplitude
factors ``A_S``, ``A_q`` (default 1: local equilibrium) and ``A_z`` (default 0: no cooling noise)
multiply the covariances.  ``S`` is symmetric and traceless (no bulk viscosity in the dilute gas):
two independent components per cell, ``S_xx = -S_yy`` and ``S_xy``, each of variance
``A_S n* T~ visc``.  ``xi`` is a shot-noise estimate of the collisional energy loss (jumps of the
order of one particle's energy, at the rate of the sink), an ansatz to be fitted to the MD
(docs/fluctuations.md#cooling-noise).

On a grid the fluxes are independent per cell with variance ``covariance/(dV h)`` over a step of
length ``h``; :func:`stochastic_fluxes` returns them integrated over the step (``x h``, so their
divergence is the state's increment).
"""

import math
import warnings
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..params import check_int, check_nonnegative, check_range

CLOSE_PACKING = math.pi / (2 * math.sqrt(3))   # largest n sigma^2 of disks
MIN_PARTICLES_PER_CELL = 1.0    # below: the rms density fluctuation of a cell exceeds its mean
WARN_PARTICLES_PER_CELL = 10.0  # below: rms relative fluctuation > 0.32 per cell, Gaussian noise
                                # drives some of many cells to N <= 0 (docs/fluctuations.md#grids)
N_NORMALS = 5                   # standard normals per cell and step: S_xx, S_xy, q_x, q_y, xi


@dataclass(frozen=True)
class Noise:
    """Strength and amplitudes of the stochastic fluxes (module docstring).

    Args:
        density: ``n* = n_H sigma^2`` of the gas the fields describe, in (0, :data:`CLOSE_PACKING`];
            1/density particles per l^2.
        stress: amplitude factor of the stress covariance (>= 0; 1 is local equilibrium).
        heat: amplitude factor of the heat-flux covariance (>= 0; 1 is local equilibrium).
        cooling: amplitude factor of the non-conserved energy noise (>= 0; 0: none).
        seed: seed of the generator (>= 0): the same seed gives the same run bit for bit.
        k_max: noise only in the modes with |k| <= k_max (1/l; None: every resolved mode), the
            fluctuating hydrodynamics of the scales beyond 2 pi/k_max (docs/fluctuations.md#band-limited-noise).
    """

    density: float
    stress: float = 1.0
    heat: float = 1.0
    cooling: float = 0.0
    seed: int = 0
    k_max: float | None = None

    def __post_init__(self):
        density = check_range("noise.density", self.density, 0.0, CLOSE_PACKING, lo_open=True)
        object.__setattr__(self, "density", float(density))
        for name in ("stress", "heat", "cooling"):
            object.__setattr__(self, name, float(check_nonnegative(f"noise.{name}", getattr(self, name))))
        object.__setattr__(self, "seed", check_int("noise.seed", self.seed, 0))
        if self.k_max is not None:
            object.__setattr__(self, "k_max", float(check_range("noise.k_max", self.k_max, 0.0, lo_open=True)))

    @property
    def amplitudes(self):
        """(A_S, A_q, A_z) as the kernel takes them."""
        return np.array([self.stress, self.heat, self.cooling])

    def band(self, mask, lap):
        """The modes that get noise: those of the scheme's ``mask`` with ``-lap = k^2 <= k_max^2``."""
        if self.k_max is None:
            return mask > 0
        return (mask > 0) & (-lap <= self.k_max ** 2 * (1 + 1e-12))

    def particles_per_cell(self, grid, band=None) -> float:
        """Mean number of particles in one cell of ``grid`` (lengths in l), ``dV/n*``; with band-limited
        noise (``k_max`` and ``band``, the rfft2-layout modes that get noise) the particles per cell of
        the same density fluctuation, ``V/(n* M)`` with ``M`` the lattice wavevectors k != 0 in ``band``
        (the fluctuation of a cell is then that of M modes, ``n* M/V``, not ``n*/dV``)."""
        if self.k_max is None or band is None:
            return float(np.prod(grid.discretization)) / self.density
        band = np.asarray(band, dtype=bool)
        m = 2 * int(band[:, 1:].sum()) + int(band[:, 0].sum()) - int(band[0, 0])
        volume = float(np.prod([b[1] - b[0] for b in grid.axes_bounds]))
        return volume / (self.density * max(m, 1))

    def check_grid(self, grid, band=None):
        """ValueError below :data:`MIN_PARTICLES_PER_CELL` particles per cell, a warning below
        :data:`WARN_PARTICLES_PER_CELL` (:meth:`particles_per_cell`; docs/fluctuations.md#grids);
        returns the number."""
        per_cell = self.particles_per_cell(grid, band)
        shape, cell = tuple(grid.shape), tuple(float(h) for h in grid.discretization)
        what = ("particles per cell" if self.k_max is None
                else f"particles per cell of the noise band |k| <= {self.k_max:g}")
        if per_cell < MIN_PARTICLES_PER_CELL:
            raise ValueError(
                f"grid {shape} has {per_cell:.3g} {what} at noise.density = {self.density:g} "
                f"(cell {cell[0]:.3g} x {cell[1]:.3g} l^2); fluctuating hydrodynamics needs at least "
                f"{MIN_PARTICLES_PER_CELL:g}: use a coarser grid "
                f"(cell area >= {MIN_PARTICLES_PER_CELL * self.density:.3g} l^2) or a smaller noise.k_max")
        if per_cell < WARN_PARTICLES_PER_CELL:
            warnings.warn(f"grid {shape} has {per_cell:.3g} {what} (< {WARN_PARTICLES_PER_CELL:g}): "
                          "the Gaussian noise is far from the particles' statistics and may drive a cell to "
                          "n <= 0 (the run then stops)", stacklevel=2)
        return per_cell


@njit(cache=True, inline="always")
def amplitudes(t, visc, cond, sink, var, amp):
    """Standard deviations ``(stress, heat flux, xi)`` of one step's fluxes at temperature ``t`` and the
    prefactors ``visc``, ``cond``, ``sink`` (module docstring; ``var`` = n* h/dV, ``amp`` = (A_S, A_q, A_z)):
    the one home of the covariances for every scheme."""
    return (math.sqrt(amp[0] * var * t * visc), math.sqrt(amp[1] * var * t * t * cond),
            math.sqrt(amp[2] * var * t * abs(sink)))


@njit(cache=True)
def stochastic_fluxes(prim, coef, z, var, amp, out):
    """Fill ``out`` (6, nx, ny) with the step-integrated stochastic fluxes (S_xx, S_xy, S_yy,
    Q_x, Q_y, Xi), ``Q = q + S.omega`` the energy flux, in :mod:`.spectral`'s flux layout.

    ``prim`` = (N, omega_x, omega_y, T~), ``coef`` the :mod:`.transport` prefactors of the cells,
    ``z`` (5, nx, ny) standard normals, ``var = n* h/dV`` (the white noise of one step on one cell),
    ``amp`` the covariance factors (A_S, A_q, A_z)."""
    for i in range(prim.shape[1]):
        for j in range(prim.shape[2]):
            wx, wy = prim[1, i, j], prim[2, i, j]
            s_amp, q_amp, x_amp = amplitudes(prim[3, i, j], coef[0, i, j], coef[1, i, j], coef[3, i, j], var, amp)
            sxx, sxy = s_amp * z[0, i, j], s_amp * z[1, i, j]
            out[0, i, j], out[1, i, j], out[2, i, j] = sxx, sxy, -sxx
            out[3, i, j] = q_amp * z[2, i, j] + sxx * wx + sxy * wy
            out[4, i, j] = q_amp * z[3, i, j] + sxy * wx - sxx * wy
            out[5, i, j] = x_amp * z[4, i, j]
