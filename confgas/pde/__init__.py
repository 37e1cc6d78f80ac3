"""Nonlinear 2D Navier–Stokes equations of the Delta model on py-pde (docs/hydrodynamics.md#nonlinear-equations).

Layout: :mod:`.equations` (pointwise physics), :mod:`.transport` (local transport prefactors),
:mod:`.schemes` (registry of spatial discretisations: :mod:`.fd`, :mod:`.fv`, :mod:`.spectral`, :mod:`.weno`),
:mod:`.reference` (homogeneous reference Delta*_H(s)), :mod:`.model` (``ConfinedGasPDE``),
:mod:`.imex` (Fourier-space IMEX Runge–Kutta solver ``"imex"``), :mod:`.ssp` (positivity-preserving SSP-RK3
``"ssp-rk3"`` and its split variant with RKL2 super-time-stepped dissipation ``"ssp-rk3-rkl2"``, for
``"weno"``), :mod:`.noise` and :mod:`.fluctuating` (fluctuating hydrodynamics: stochastic fluxes and the
solver ``"fluctuating"``), :mod:`.initial` and :mod:`.modes` (initial states, mode amplitudes), :mod:`.storage` (HDF5
tracker), :mod:`.run` (``run``, ``run_scene``), :mod:`.reader` (``open_run``: a run as xarray objects),
``__main__`` (CLI).
"""

from ..lazy import attributes

_PUBLIC = {"ConfinedGasPDE": "model", "make_grid": "model", "make_state": "model", "MODE_FIELDS": "modes",
           "mode_amplitude": "modes", "mode_amplitudes": "modes", "open_run": "reader", "run_scene": "run"}
__all__ = sorted(_PUBLIC)
__getattr__ = attributes(__name__, _PUBLIC, first=".model")   # imported on first use: --help loads no solver
