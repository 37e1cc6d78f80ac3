"""Strong-stability-preserving solvers for the ``"weno"`` scheme: ``"ssp-rk3"`` and its
operator-split variant with super-time-stepped dissipation.

``confgas-ssp-rk3``: SSP-RK3 of Shu & Osher (J. Comput. Phys. 77, 439 (1988)), each stage a
positivity-limited forward-Euler step E (:func:`confgas.pde.weno.positive_euler_step`):

    u1 = E(u, s),   u2 = 3/4 u + 1/4 E(u1, s + dt),   u_new = 1/3 u + 2/3 E(u2, s + dt/2).

Every stage is a convex combination of admissible states, so N > 0 and T~ > 0 after each step
when every stage meets the time-step condition of :mod:`.weno` (its SSP coefficient is 1: the
condition of one Euler step).  The step is ``cfl`` times the bound at the step's start (the
positivity condition and diffusive stability; :func:`confgas.pde.weno.positive_euler_step` with
dt < 0); if a later stage violates the condition, the step is retried with half of it.  Third
order in time.

``confgas-ssp-rk3-rkl2``: Strang splitting of du/ds = H(u) + P(u), H the Euler fluxes and the
sources, P the dissipative (stress, heat, Dufour) fluxes (:data:`confgas.pde.weno.EULER`,
:data:`~confgas.pde.weno.DISSIPATIVE`):

    u_new = P(dt/2) o H(dt) o P(dt/2) u,

with the P halves of successive steps merged (P(a) P(b) = P(a + b); only the interval's last half
is applied alone).  H: the nine-stage SSP(9,3) of Ketcheson (SIAM J. Sci. Comput. 30, 2113 (2008);
third order, SSP coefficient 6: six times the step of one limited Euler step for nine
evaluations, half of SSP-RK3's evaluations per unit time), on the Euler part alone, so its
time-step condition has no diffusive limit; step ``cfl`` x that bound.  At that step the scheme is
also linearly stable: for linear advection (upwind-5 interpolation with the flux correction) SSP(9,3)
is stable to dt (|w_x| + c)/h_x + dt (|w_y| + c)/h_y <= 3.01, the bound gives <= 3 (SSP(16,3),
coefficient 12, would be unstable at its bound 6: stable to 4.33).  The step is set by positivity,
not by an error estimate: where that bound is loose against the flow's time scales (coarse grids in
smooth flow) the time error dominates (test_pde_ssp_split; ``cfl`` lowers it), while in the
clustering runs it stays below the grid differences (MD seed 1 on 128^2, s <= 12, against cfl = 0.3:
0.0075 % of the peak |w_perp| for the k_min modes, against 0.026 % between 128^2 and 256^2;
docs/hydrodynamics.md#time-stepping).
P: RKL2 super-time-stepping (:mod:`.rkl`) with as many stages as its stability needs (forward-Euler
limit :data:`FE_DIFFUSION_NUMBER` h^2/max(nu, chi)).  Second order in time; the diffusive limit ~h^2 is
replaced by the advective one ~h, at the cost of ~2 sqrt(dt/dt_FE) evaluations of P per step
(each ~0.6 of one of H).  Positivity: H keeps N > 0 and T~ > 0 as above; P moves no mass, and if
an RKL2 stage is unphysical (RKL2 is not a convex combination of Euler steps) that P step is redone
by SSP-RK3 steps of the dissipative Euler step limited against the zero flux, which keeps T~ > 0 for any step.

With noise (a model with ``fluctuations``; split solver only) the step is

    u_new = P(dt/2) o H(dt) o W(dt) o P(dt/2) u,

``W`` the limited face noise of one step (:mod:`.weno_noise`), drawn from a generator seeded with
``noise.seed`` at the state after the first P half (Ito; weak order 1 with the state-dependent
amplitudes).  Between two noise increments lies one whole P(dt), with the noise at its middle, so a
linear diffusive mode ``dx = -lambda x ds + sigma dW`` has the stationary variance
``sigma^2 h/(2 sinh(lambda h))``, the exact ``sigma^2/(2 lambda)`` to O((lambda h)^2).  The step is
chosen before the noise is drawn (from the state at its start: adaptive steps stay non-anticipating);
if the noise then makes a stage of H violate the time-step condition, H alone is split into 2, 4, ...
substeps, so the noise of a step is never redrawn (no selection of the realisations).

One :class:`Stepper` per solve takes the steps (py-pde calls its :meth:`Stepper.advance`); an attempt
returns a :class:`StepResult`.
"""

import functools
import math
from typing import NamedTuple

import numpy as np

from ..errors import UnphysicalStateError
from . import equations as eq
from . import rkl, weno
from .weno_noise import N_FACE_NORMALS

SOLVER_NAME = "confgas-ssp-rk3"             # py-pde registry names (unique to this package)
SPLIT_SOLVER_NAME = "confgas-ssp-rk3-rkl2"
def _tableau(stages, h):
    """An SSP method as ``ssp_step`` (:class:`_SSPSolver`) takes it: ``stages`` of ``(a_u, a_q, b,
    save)``, stage k = a_u u + a_q q + b E(stage k-1, h dt), E the limited Euler step, q the
    output of the stage marked ``save``; the coefficients are >= 0 and sum to 1 (convex
    combinations of Euler steps of length h dt: SSP coefficient 1/h).  Returns ``(((a_u, a_q, b,
    save, c), ...), h)``, c the time of each stage's input in units of dt (the stages applied to
    du/ds = 1)."""
    rows, y, q = [], 0.0, 0.0
    for a_u, a_q, b, save in stages:
        rows.append((a_u, a_q, b, save, y))
        y = a_q * q + b * (y + h)
        q = y if save else q
    return tuple(rows), h


SSP33 = _tableau(((0.0, 0.0, 1.0, False), (0.75, 0.0, 0.25, False), (1.0 / 3.0, 0.0, 2.0 / 3.0, False)), 1.0)
# SSP(9,3) (Ketcheson, SIAM J. Sci. Comput. 30, 2113 (2008): SSP(n^2,3), n = 3): SSP coefficient 6
SSP93 = _tableau(((0.0, 0.0, 1.0, True),) + ((0.0, 0.0, 1.0, False),) * 4 + ((0.0, 0.6, 0.4, False),)
                 + ((0.0, 0.0, 1.0, False),) * 3, 1.0 / 6.0)
FE_DIFFUSION_NUMBER = 0.16   # forward-Euler limit of P: dt <= 0.16 h^2/max(nu, chi).  Its largest eigenvalue is
                             # 10.89 chi/h^2 (power iteration at the homogeneous state: 2 (56/24)^2, the heat-flux
                             # stencil), and chi = max(nu, chi) > 1.17 nu always (kappa*/eta* >= 2.46 on both
                             # branches, alpha >= 0.3), so the stress (~12.7 nu/h^2) never sets it: 2/10.89 = 0.184,
                             # over 1.125 (the face interpolation of the prefactors overshoots the cells' maximum
                             # by at most 1/8) = 0.163
NOISE_DIFFUSION_NUMBER = 0.08  # with noise dt <= 0.08 h^2/max(nu, chi): the largest dissipative rate (above) x dt
                               # <= 1/1.125 x 1.125 = 1, where RKL2 damps like exp (grid-scale variance ~8 % low;
                               # docs/fluctuations.md#finite-volume-noise), not like its stiff |R| ~ 1/2


# a stage beyond the transport table is retried with half the step (adaptive steps): an explicit stage is not a
# state of the flow, and in a cold cell of a fast cluster it can undershoot to a temperature the accepted step
# never reaches; the accepted state is checked as before (docs/hydrodynamics.md#time-stepping)
RETRIED = (eq.OUT_OF_TABLE,)


class _SSPSolver:
    """SSP-RK3 with positivity-limited stages, or its split variant (:mod:`confgas.pde.ssp`); the
    py-pde solver classes of :func:`solver_class` mix it with ``pde.solvers.base.SolverBase``.

    Args:
        pde: a :class:`~confgas.pde.model.ConfinedGasPDE` with ``scheme="weno"``.
        backend: only ``"numpy"`` (the kernels are compiled by themselves).
        adaptive: step ``cfl`` x the bound of the time-step condition (True) or the fixed ``dt``.
        cfl: fraction of the bound, in (0, 1].
        tolerance: not used (the step follows from stability and positivity, not an error
            estimate); accepted so that :func:`confgas.pde.run.run` can pass it.
        rng_state: with noise, the ``bit_generator.state`` to continue from (a checkpoint's); the
            generator sits in ``info["rng"]``.
    """

    split = False
    dt_min = 1e-10
    h_splits = 10     # with noise: H of a step in at most 2^10 substeps before the step is given up

    def __init__(self, pde, *, backend="numpy", adaptive=True, cfl=0.9, tolerance=None, rng_state=None):
        disc_class = getattr(pde, "scheme_class", None)
        if disc_class is None or not hasattr(disc_class, "positive_euler_step"):
            raise ValueError(f'solver "{self.name}" needs a confgas.pde.ConfinedGasPDE with '
                             'scheme = "weno" (its positivity-limited Euler step)')
        if not 0.0 < cfl <= 1.0:
            raise ValueError(f"cfl = {cfl!r} must lie in (0, 1]")
        noise = getattr(pde, "fluctuations", None)
        if noise is not None and not self.split:
            raise ValueError(f'solver "{self.name}" has no noise: use solver "ssp-rk3-rkl2" for the weno scheme '
                             "with fluctuations")
        super().__init__(pde, backend="numpy")
        self.adaptive, self.cfl, self.rng_state = bool(adaptive), float(cfl), rng_state

    def make_stepper(self, state, dt=None):
        # adaptive steps need no initial dt (py-pde warns if none is given)
        return super().make_stepper(state, dt=self.dt_default if dt is None and self.adaptive else dt)

    def _make_inner_stepper(self, state):
        from pde.tools.math import OnlineStatistics

        self.info["dt_adaptive"] = self.adaptive
        self.info["dt_statistics"] = OnlineStatistics()
        self.info.setdefault("rejected", 0)
        if self.split:
            self.info["rkl_stages"] = OnlineStatistics()
            self.info["p_fallbacks"] = 0
        stepper = Stepper(self.pde, state.grid, self.info, split=self.split, cfl=self.cfl if self.adaptive else None,
                          dt_fixed=None if self.adaptive else float(self.info["dt"]), h_splits=self.h_splits,
                          rng_state=self.rng_state)
        return functools.partial(stepper.advance, dt_min=self.dt_min)


class StepResult(NamedTuple):
    """What an attempted step (or a sequence of stages) gives: ``status`` (``equations.OK``,
    ``weno.STEP_TOO_LARGE`` or a failure), ``where`` (flat index of the first bad cell, -1), the time ``t``
    and input ``u`` of the failed stage, and the step ``dt`` taken or tried."""

    status: int
    where: int
    t: float
    u: np.ndarray
    dt: float


class Stepper:
    """The steps of the SSP solvers (module docstring) of ``pde`` on ``grid``, counting into ``info``;
    ``split``: the Strang-split solver (with the noise of a model with ``fluctuations``); ``cfl``: adaptive
    steps of that fraction of the time-step condition's bound, None: the fixed steps ``dt_fixed``;
    ``h_splits``: with noise, H of a step in at most 2^h_splits substeps."""

    def __init__(self, pde, grid, info, *, split, cfl, dt_fixed, h_splits, rng_state=None):
        self.pde, self.grid, self.info = pde, grid, info
        self.split, self.cfl, self.dt_fixed, self.h_splits = split, cfl, dt_fixed, h_splits
        self.disc = pde.discretisation(grid)
        self.parts = weno.EULER if split else weno.ALL
        shape = (4, *grid.shape)
        self.stage, self.new, self.half, self.saved, self.noisy, self.sub = (np.empty(shape) for _ in range(6))
        self.noise = pde.fluctuations
        if self.noise is not None:
            band, stiffness = self.disc.noise_band(self.noise)
            self.noise.check_grid(grid, band)
            self.noise_number = NOISE_DIFFUSION_NUMBER / stiffness if stiffness > 0 else math.inf   # its stiffest mode
            self.rng = info["rng"] = np.random.default_rng(self.noise.seed)
            if rng_state is not None:
                self.rng.bit_generator.state = rng_state
            self.normals = (N_FACE_NORMALS, *grid.shape)
            info.setdefault("noise_limited", 0)
            info.setdefault("noise_faces", 0)

    def fail(self, status, where, t, u):
        """The error of a stage whose input ``u`` is unphysical: :meth:`ConfinedGasPDE.check
        <confgas.pde.model.ConfinedGasPDE.check>` names the cause and cell."""
        self.pde.check(u, t, self.grid)
        return self.pde.stage_error(status, where, t, self.grid, self.pde.coldest_cell(u, where, self.pde.delta_h(t)))

    def ssp_step(self, u, t, dt, dt_max, out, tableau, parts=None) -> StepResult:
        """One SSP step of ``parts`` (default: the solver's) into ``out``; ``dt`` None: ``cfl`` x the bound
        at ``u`` over the tableau's Euler fraction, at most ``dt_max``."""
        pde, disc, parts = self.pde, self.disc, self.parts if parts is None else parts
        stages, fraction = tableau
        current = u
        for a_u, a_q, b, save, c in stages:
            # the kernel's dt < 0: that fraction of the bound of the time-step condition at its input
            status, where, step = disc.positive_euler_step(current, -self.cfl if dt is None else dt * fraction,
                                                           *pde.reference.rates(t + c * (dt or 0.0)), self.stage, parts)
            if status == eq.OK and dt is None:          # the first stage set the step
                dt = step / fraction
                if dt > dt_max:                         # the last step of the interval
                    dt = dt_max
                    status, where, _ = disc.positive_euler_step(current, dt * fraction, *pde.reference.rates(t),
                                                                self.stage, parts)
            if status != eq.OK:
                return StepResult(status, where, t + c * (dt or 0.0), current, step / fraction if dt is None else dt)
            np.multiply(self.stage, b, out=out)
            if a_u:
                out += a_u * u
            if a_q:
                out += a_q * self.saved
            if save:
                self.saved[...] = out
            current = out
        return StepResult(eq.OK, -1, t, u, dt)

    def dissipate(self, u, t, tau, out):
        """P(tau) by RKL2 from ``u`` into ``out``; ``(status, where)``.  If an RKL2 stage is
        unphysical (a heat or Dufour flux draining a cold cell: not stiff, but it outruns a long
        step), P(tau) by SSP-RK3 steps of the limited dissipative Euler step instead
        (:func:`confgas.pde.weno.positive_euler_step` with DISSIPATIVE: positive for any step,
        stable below the forward-Euler limit)."""
        pde, disc = self.pde, self.disc
        status, where, _, diffusive = disc.step_bounds(u, *pde.reference.rates(t))
        if status != eq.OK:
            return status, where
        s = rkl.stages(tau, FE_DIFFUSION_NUMBER * diffusive)
        self.info["rkl_stages"].add(s)

        def rate(y, time, dy):
            return disc.dissipative_rate(y, dy, pde.delta_h(time))[0]

        if rkl.step(rate, u, t, tau, s, out) == eq.OK and eq.primitives(out, self.stage)[0] == eq.OK:
            return eq.OK, -1
        self.info["p_fallbacks"] += 1
        current, done = u.copy(), 0.0
        while tau - done > 1e-12 * tau:
            status, where, _, diffusive = disc.step_bounds(current, *pde.reference.rates(t + done))
            if status != eq.OK:
                return status, where
            h = min(tau - done, FE_DIFFUSION_NUMBER * diffusive)
            status, where, *_ = self.ssp_step(current, t + done, h, h, out, SSP33, weno.DISSIPATIVE)
            if status != eq.OK:
                return status, where
            current[...] = out
            done += h
        return eq.OK, -1

    def euler_substeps(self, u, t, dt, out) -> StepResult:
        """H(dt) from the noisy ``u`` into ``out``, in 2, 4, ... substeps while a stage violates the
        time-step condition (the noise of the step is kept)."""
        for split in range(self.h_splits + 1):
            pieces = 2 ** split
            h, current = dt / pieces, u
            for p in range(pieces):
                result = self.ssp_step(current, t + p * h, h, h, out, SSP93)
                if result.status != eq.OK:
                    break
                if p < pieces - 1:
                    self.sub[...] = out
                    current = self.sub
            if result.status != weno.STEP_TOO_LARGE:
                break
            self.info["rejected"] += 1
        return result._replace(dt=dt)

    def add_noise(self, u, t, dt, out):
        """W(dt) of the module docstring from ``u`` into ``out``; ``(status, where)``."""
        z = self.rng.standard_normal(self.normals)
        status, where, limited = self.disc.stochastic_step(u, self.pde.delta_h(t), z, self.noise, dt, out)
        self.info["noise_limited"] += limited
        self.info["noise_faces"] += 2 * u[0].size
        return status, where

    def strang(self, u, t, dt, dt_max, out, pending) -> StepResult:
        """``H(dt) P(pending + dt/2)`` into ``out`` (with noise ``H(dt) W(dt) P(pending + dt/2)``): the
        Strang step with the second half of the previous step's P (``pending``) merged into this one's
        first (``dt`` None: ``cfl`` x the bound of H at ``u``)."""
        pde, disc, noise = self.pde, self.disc, self.noise
        if dt is None or noise is not None:
            status, where, bound, diffusive = disc.step_bounds(u, *pde.reference.rates(t))
            if status != eq.OK:
                return StepResult(status, where, t, u, math.nan)
            if noise is not None and dt is not None and dt > self.noise_number * diffusive:
                raise ValueError(f"dt = {dt:g} exceeds the limit {self.noise_number * diffusive:g} of the "
                                 f"noise at s = {t:g} (largest dissipative rate x dt <= 1); use a smaller dt or "
                                 "adaptive = True")
            if dt is None:
                dt = self.cfl * bound / SSP93[1]
                if noise is not None:
                    dt = min(dt, self.noise_number * diffusive)
        dt = min(dt, dt_max)
        status, where = self.dissipate(u, t - pending, pending + 0.5 * dt, self.half)
        if status != eq.OK:       # even the positive fallback: a cell beyond the table, say so
            return StepResult(status, where, t, u, dt)
        if noise is None:
            return self.ssp_step(self.half, t, dt, dt, out, SSP93)._replace(dt=dt)
        status, where = self.add_noise(self.half, t, dt, self.noisy)
        if status != eq.OK:
            return StepResult(status, where, t, self.half, dt)
        return self.euler_substeps(self.noisy, t, dt, out)

    def attempt(self, u, t, dt, dt_max, out, pending) -> StepResult:
        """One step from ``u`` at ``t`` into ``out`` (``dt`` None: adaptive)."""
        if self.split:
            return self.strang(u, t, dt, dt_max, out, pending)
        return self.ssp_step(u, t, dt, dt_max, out, SSP33)

    def advance(self, state_data, t_start, t_end, *, dt_min):
        """Evolve ``state_data`` in place from ``t_start`` to ``t_end`` (py-pde's inner stepper); returns the
        time reached.  A step the time-step condition rejects is halved (adaptive) or refused (fixed)."""
        pde, grid, info = self.pde, self.grid, self.info
        u = np.array(state_data)
        t, pending = t_start, 0.0     # P(pending) is still to be applied to u (split solver)
        while t_end - t > 1e-12 * max(1.0, abs(t_end)):
            dt = None if self.cfl is not None else self.dt_fixed
            while True:
                result = self.attempt(u, t, dt, t_end - t, self.new, pending)
                dt = result.dt
                if result.status == eq.OK:
                    break
                too_large = result.status == weno.STEP_TOO_LARGE
                if not (too_large or (result.status in RETRIED and self.cfl is not None)):
                    raise self.fail(result.status, result.where, result.t, result.u)
                if self.cfl is None:
                    raise ValueError(f"dt = {dt:g} violates the positivity time-step condition of the "
                                     f"weno scheme at s = {result.t:g}; use a smaller dt or adaptive = True")
                info["rejected"] += 1
                dt *= 0.5
                if dt < dt_min:
                    if not too_large:
                        raise self.fail(result.status, result.where, result.t, result.u)
                    break
            if not (dt >= dt_min or (result.status == eq.OK and dt == t_end - t)):
                raise UnphysicalStateError(
                    f"the time step {dt:g} fell below {dt_min:g} (positivity and stability bound)",
                    time=t, where=pde.describe_cell(grid, result.where) if result.where >= 0 else None)
            u[...] = self.new
            t += dt
            pending = 0.5 * dt if self.split else 0.0
            info["steps"] += 1
            info["dt_statistics"].add(dt)
        if pending > 0.0:
            status, where = self.dissipate(u, t - pending, pending, self.new)
            if status != eq.OK:
                raise self.fail(status, where, t - pending, u)
            u[...] = self.new
        pde.check(u, t, grid)
        state_data[...] = u
        return t


@functools.cache
def solver_class(split=False):
    """The py-pde solver class ``"confgas-ssp-rk3"`` (``split``: ``"confgas-ssp-rk3-rkl2"``).
    Created on first use: py-pde registers every solver class when it is defined, and importing
    confgas must not change py-pde's registry."""
    from pde.solvers.base import SolverBase

    if split:
        class SSPRK3RKL2Solver(_SSPSolver, SolverBase):
            name, split = SPLIT_SOLVER_NAME, True
        return SSPRK3RKL2Solver

    class SSPRK3Solver(_SSPSolver, SolverBase):
        name = SOLVER_NAME
    return SSPRK3Solver
