"""Nonlinear 2D Navier–Stokes equations of the Delta model on py-pde (docs/hydrodynamics.md#nonlinear-equations).

Layout: :mod:`.equations` (pointwise physics), :mod:`.transport` (local transport prefactors),
:mod:`.schemes` (registry of spatial discretisations: :mod:`.fd`, :mod:`.fv`, :mod:`.spectral`, :mod:`.weno`),
:mod:`.reference` (homogeneous reference Delta*_H(s)), :mod:`.model` (``ConfinedGasPDE``),
:mod:`.imex` (Fourier-space IMEX Runge–Kutta solver ``"imex"``), :mod:`.ssp` (positivity-preserving SSP-RK3
``"ssp-rk3"``), :mod:`.initial` and :mod:`.modes` (initial states, mode amplitudes), :mod:`.storage` (HDF5
tracker), :mod:`.run` (``run``, ``run_scene``), :mod:`.reader` (``open_run``: a run as xarray objects),
``__main__`` (CLI).
"""

from pathlib import Path

from ..numba_cache import refresh
from . import equations, fd, fv, imex, reference, schemes, spectral, ssp, transport, weno
from .model import ConfinedGasPDE, make_grid, make_state
from .modes import MODE_FIELDS, mode_amplitude, mode_amplitudes
from .reader import open_run
from .run import run_scene

_THEORY = Path(__file__).parent.parent / "theory"
refresh([equations.primitives, transport.local_coefficients, fd.rhs, fv.rhs, spectral._nodal_fluxes,
         imex.implicit_operator, reference._integrate,
         weno.rhs, weno.positive_euler_step],
        [_THEORY / f"{m}.py" for m in ("lookup", "closed_forms", "normal_solutions")])

__all__ = ["MODE_FIELDS", "ConfinedGasPDE", "make_grid", "make_state", "mode_amplitude", "mode_amplitudes",
           "open_run", "run_scene"]
