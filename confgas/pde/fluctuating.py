"""Stochastic solver ``"fluctuating"``: the scaled equations with the stochastic fluxes of
:mod:`.noise`, in Fourier space (docs/fluctuations.md#time-stepping).

Split as the IMEX solver does (:mod:`.imex`), ``du/ds = L0 x + N(u) + noise`` with ``x`` the
spectrum of u - u_H, ``L0`` the exact linearisation about the uniform state moving with the
centre of mass (:func:`confgas.pde.imex.implicit_operator`) and ``N = F - L0 x``.  One step of
length ``h`` is the trapezoidal predictor–corrector of Delong, Griffith, Vanden-Eijnden & Donev
(Phys. Rev. E 87, 033302 (2013)), implicit (Crank–Nicolson) in ``L0``, explicit (Heun) in ``N``,
with one noise increment ``W`` per step:

    x* = (I - h L0/2)^-1 [x + h L0 x/2 + h N(x) + W]
    x' = (I - h L0/2)^-1 [x + h L0 x/2 + h (N(x) + N(x*))/2 + W]

``W`` is the step-integrated stochastic increment at the step's start (Ito;
:meth:`~confgas.pde.spectral.Spectral.stochastic_increment_hat`).  Order: deterministic, 2;
weak, 2 for additive noise and 1 in general (the noise amplitudes follow the state).  For the
linearised equations the stationary covariance of every mode is exact at any step: for
``dx = -lambda x ds + sigma dW`` the scheme's stationary variance is ``sigma^2/(2 lambda)`` for all
``h lambda`` (Crank–Nicolson), so static structure factors carry no time-step error and the step
is set by the dynamics to be resolved.  With no noise the solver is the deterministic
Crank–Nicolson/Heun IMEX scheme.
"""

import functools
import math

import numpy as np

from . import equations as eq
from . import imex
from .noise import N_NORMALS

SOLVER_NAME = "confgas-fluctuating"   # py-pde registry name (unique to this package)
CFL = 0.5    # default step: CFL (|w| + sqrt(T~)) h/dx at the start (sound at the grid scale resolved); the
             # granular steady states need less (docs/fluctuations.md#time-stepping)


class Stepper:
    """One step of the module docstring for ``pde`` on ``grid``, its noise drawn from a generator
    seeded with ``pde.fluctuations.seed`` (none if ``pde.fluctuations`` is None)."""

    def __init__(self, pde, grid):
        self.pde, self.grid = pde, grid
        self.disc = pde.discretisation(grid)
        self.symbols = imex.operator_symbols(self.disc)
        self.noise = pde.fluctuations
        if self.noise is not None:   # ConfinedGasPDE admits fluctuations only with a fluctuating scheme
            self._band = self.noise.band(self.disc.mask, self.symbols[3])
            self.noise.check_grid(grid, self._band)
            self.rng = np.random.default_rng(self.noise.seed)
            self._var_per_step = self.noise.density / float(np.prod(grid.discretization))
            self._shape = (N_NORMALS, *grid.shape)

    def default_dt(self, u):
        """:data:`CFL` times the acoustic–advective limit of the state ``u``."""
        n = u[0]
        sound = np.sqrt(np.maximum(2 * u[3] / n - (u[1] ** 2 + u[2] ** 2) / n ** 2, 0.0))
        rate = max(float(np.max(np.abs(u[1 + a] / n) + sound)) / h for a, h in enumerate(self.grid.discretization))
        return CFL / rate

    def _rate(self, u, x, t, out, when):
        if not self.pde.rate_hat(self.disc, u, x, t, out):
            self.pde.check(u, t, self.grid)
            raise self.pde.stage_failure(when)

    def increment(self, u, t, h):
        """The noise increment W over a step of length ``h`` from the state ``u`` at time ``t``
        (a spectrum; the next normals of the generator)."""
        w = np.empty((4, *self.symbols[0].shape), dtype=complex)
        z = self.rng.standard_normal(self._shape)
        status, _ = self.disc.stochastic_increment_hat(u, self.pde.delta_h(t), z, self._var_per_step * h,
                                                       self.noise.amplitudes, self._band, w)
        if status != eq.OK:
            self.pde.check(u, t, self.grid)
            raise self.pde.stage_failure("in the noise of a step")
        return w

    def step(self, x, u, t, h):
        """``(x_new, u_new)``: one step of length ``h`` from the spectrum ``x`` of u - u_H (state
        ``u``) at time ``t``."""
        pde, disc, sym = self.pde, self.disc, self.symbols
        coef = imex.operator_rates(pde, t, frame=imex.frame_velocity(u))
        f0, lx, r = np.empty_like(x), np.empty_like(x), np.empty_like(x)
        self._rate(u, x, t, f0, "at the start of a step")
        imex.implicit_operator(*sym, coef, 0.0, x, lx)
        base = x + (0.5 * h) * lx
        if self.noise is not None:
            base += self.increment(u, t, h)
        np.add(base, h * (f0 - lx), out=r)                              # x + h L0 x/2 + h N(x) + W
        x_star = np.empty_like(x)
        imex.implicit_operator(*sym, coef, 0.5 * h, r, x_star)
        f1, lx1 = np.empty_like(x), np.empty_like(x)
        self._rate(disc.state(x_star), x_star, t + h, f1, "in the predictor")
        imex.implicit_operator(*sym, coef, 0.0, x_star, lx1)
        np.add(base, (0.5 * h) * ((f0 - lx) + (f1 - lx1)), out=r)        # ... + h (N(x) + N(x*))/2 + W
        x_new = np.empty_like(x)
        imex.implicit_operator(*sym, coef, 0.5 * h, r, x_new)
        return x_new, disc.state(x_new)


@functools.cache
def solver_class():
    """The py-pde solver class ``"confgas-fluctuating"``.  Created on first use: py-pde registers
    every solver class when it is defined, and importing confgas must not change its registry."""
    from pde.solvers.base import SolverBase

    class FluctuatingSolver(SolverBase):
        """Fixed-step stochastic solver of :mod:`confgas.pde.fluctuating` for
        :class:`~confgas.pde.model.ConfinedGasPDE` (noise: its ``fluctuations``).

        Args:
            pde: the :class:`~confgas.pde.model.ConfinedGasPDE` (a scheme with stochastic fluxes if
                it has ``fluctuations``).
            backend: only ``"numpy"`` (the kernels are compiled by themselves).
            adaptive: must be False (the steps are fixed: an error estimate of one noise
                realisation does not control the statistics).
            tolerance: not used; accepted so that :func:`confgas.pde.run.run` can pass it.
            rng_state: the noise generator's ``bit_generator.state`` to continue from (a checkpoint's);
                the generator sits in ``info["rng"]``.
        """

        name = SOLVER_NAME

        def __init__(self, pde, *, backend="numpy", adaptive=False, tolerance=None, rng_state=None):
            if not hasattr(pde, "rate_hat"):
                raise ValueError(f'solver "{SOLVER_NAME}" solves confgas.pde.ConfinedGasPDE only, '
                                 f"not {type(pde).__name__}")
            if adaptive:
                raise ValueError('solver "fluctuating" takes fixed steps: adaptive must be false '
                                 "(dt: the step, default CFL 0.5 of the sound at the grid scale)")
            super().__init__(pde, backend="numpy")
            self.rng_state = rng_state

        def make_stepper(self, state, dt=None):
            self._stepper = Stepper(self.pde, state.grid)
            if self._stepper.noise is not None:
                if self.rng_state is not None:
                    self._stepper.rng.bit_generator.state = self.rng_state
                self.info["rng"] = self._stepper.rng
            dt = self._stepper.default_dt(state.data) if dt is None else dt
            return super().make_stepper(state, dt=dt)

        def _make_inner_stepper(self, state):
            stepper, pde, grid = self._stepper, self.pde, state.grid
            disc = stepper.disc

            def inner(state_data, t_start, t_end):
                u = np.array(state_data)
                x = disc.deviation_spectrum(u)
                t, dt = t_start, float(self.info["dt"])
                steps = max(1, math.ceil((t_end - t_start) / dt - 1e-9))
                h = (t_end - t_start) / steps
                for _ in range(steps):
                    x, u = stepper.step(x, u, t, h)
                    t += h
                self.info["steps"] += steps
                pde.check(u, t, grid)
                state_data[...] = u
                return t

            return inner

    return FluctuatingSolver
