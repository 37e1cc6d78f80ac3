"""``ConfinedGasPDE``: the nonlinear 2D Navier–Stokes equations of the Delta model on py-pde.

The state is a :class:`pde.FieldCollection` ``[n, m, e]`` (scalar N = n/n_H, vector
M = N omega, scalar E) of the conservative scaled variables of :mod:`confgas.pde.equations`, on a
periodic :class:`pde.CartesianGrid` in units of l = 1/(n_H sigma); time is the collision time s.
The right-hand side is a compiled (``@njit(cache=True)``) kernel of the chosen discretisation
(registry :mod:`.schemes`): ``"fd"`` (:mod:`.fd`, conservative second-order finite volume, compact
stencils, Rhie–Chow), ``"fv"`` (:mod:`.fv`, shock-capturing finite volume, MUSCL/Rusanov),
``"weno"`` (:mod:`.weno`, WENO5-Z/HLLC with a positivity-preserving flux limiter) or
``"spectral"`` (:mod:`.spectral`); it runs on py-pde's ``numpy`` backend, so py-pde compiles
nothing per ``solve()`` and a new process loads the kernels from the Numba cache.  Solvers: any
of py-pde's explicit ones (``"runge-kutta"``, RK45), ``"imex"`` (:mod:`.imex`, Fourier-space
IMEX Runge–Kutta with embedded error control, for schemes with a linearisation), ``"ssp-rk3"`` and
``"ssp-rk3-rkl2"`` (:mod:`.ssp`, positivity-preserving, for ``"weno"``; the latter also with
``fluctuations``, the face noise of :mod:`.weno_noise`) and ``"fluctuating"`` (:mod:`.fluctuating`, the
stochastic equations in the ``"spectral"`` scheme).

Guards: after every accepted step the post-step hook checks the state and raises
:class:`confgas.errors.UnphysicalStateError` (cause, time, cell and position) for N <= 0,
T <= 0, NaN/inf, a local Delta* outside the table or (Enskog) a local packing fraction beyond
the gas.  A right-hand side evaluated on an unphysical intermediate stage returns NaN, so adaptive
steppers reject the step.
"""

import math
import threading
from pathlib import Path

import numpy as np
from pde import CartesianGrid, FieldCollection, ScalarField, VectorField
from pde.pdes.base import PDEBase

from ..errors import UnphysicalStateError
from ..numba_cache import refresh
from ..params import check_alpha, check_positive
from ..theory import D_FAR, TransportTable, heating_tail, lookup
from . import equations as eq
from . import fd, fluctuating, fv, imex, noise, reference, schemes, solvers, spectral, ssp, transport, weno, weno_noise  # noqa: F401
from . import transforms as tf
from .modes import check_wavevector
from .reference import Reference, delta_h

# the stale-cache guard (confgas.numba_cache), before any kernel loads from Numba's cache: every
# kernel module is imported by now, and every solve goes through this module
refresh([eq.primitives, transport.local_coefficients, transport.local_coefficients_dense, fd.rhs, fv.rhs,
         spectral._nodal_fluxes, imex.implicit_operator, reference._integrate, weno.rhs, weno.positive_euler_step,
         noise.stochastic_fluxes, weno_noise.face_fluxes, weno_noise.limited_increment],
        [Path(__file__).parent.parent / "theory" / f"{m}.py"
         for m in ("lookup", "closed_forms", "normal_solutions", "enskog")])


def make_grid(box, shape) -> CartesianGrid:
    """Periodic grid ``[0, Lx] x [0, Ly]`` (units l) with ``shape = (nx, ny)`` cells."""
    lx, ly = (float(check_positive("box", v)) for v in box)
    return CartesianGrid([[0, lx], [0, ly]], [int(v) for v in shape], periodic=True)


def make_state(grid, n, m, e) -> FieldCollection:
    """FieldCollection ``[n, m, e]`` from arrays (n, e: (nx, ny); m: (2, nx, ny))."""
    return FieldCollection([ScalarField(grid, n, label="n"), VectorField(grid, m, label="m"),
                            ScalarField(grid, e, label="e")])


class ConfinedGasPDE(PDEBase):
    """Scaled nonlinear Navier–Stokes equations of the Delta model
    (docs/hydrodynamics.md#scaled-conservative-equations, seed (2.12)–(2.16)).

    Args:
        alpha: coefficient of normal restitution, 0 < alpha <= 1.
        delta_star0: Delta*_H(0) of the homogeneous reference.
        scheme: a registered scheme (:data:`confgas.pde.schemes.SCHEMES`): ``"spectral"``
            (pseudo-spectral, 2/3 dealiased), ``"fd"`` (conservative second-order finite-volume
            scheme with compact stencils and Rhie–Chow pressure coupling) or ``"fv"``
            (shock-capturing finite-volume scheme, MUSCL/Rusanov; explicit solvers only).
        table: a :class:`~confgas.theory.TransportTable` for ``alpha`` (built if omitted); one with
            ``density > 0`` gives the Enskog equations at that mean density (docs/enskog.md#nonlinear-equations;
            schemes with ``dense``: spectral, weno).
        fluctuations: a :class:`~confgas.pde.noise.Noise`: the stochastic fluxes of fluctuating
            hydrodynamics (docs/fluctuations.md), in the schemes with ``fluctuating`` (spectral: solver
            ``"fluctuating"``; weno: ``"ssp-rk3-rkl2"``); None (default): the deterministic equations.
        fft_threads: threads of the Fourier transforms, an integer >= 1; None: the environment's
            ``CONFGAS_FFT_THREADS`` when the model is made (:func:`confgas.pde.schemes.fft_threads`), default 1.
        transforms: the Fourier transform library, ``"scipy"``, ``"fftw"`` or ``"fftw-measure"`` (pyfftw, the extra
            ``confgas[fftw]``; the last faster but not bit for bit the same in another process:
            :mod:`confgas.pde.transforms`); None: the environment's ``CONFGAS_TRANSFORMS`` when the model is made
            (:func:`confgas.pde.transforms.backend_name`), default ``"fftw"`` where pyfftw is installed, else
            ``"scipy"``.
    """

    explicit_time_dependence = True

    def __init__(self, alpha, delta_star0, *, scheme="spectral", table=None, fluctuations=None, fft_threads=None,
                 transforms=None):
        super().__init__()
        self.fft_threads = schemes.fft_threads(fft_threads)
        self.transforms = tf.backend_name(transforms)
        if fluctuations is not None and not isinstance(fluctuations, noise.Noise):
            raise ValueError(f"fluctuations = {fluctuations!r} must be a confgas.pde.noise.Noise or None")
        if fluctuations is not None and not schemes.get(scheme).fluctuating:
            raise ValueError(f'fluctuations need a scheme with stochastic fluxes; scheme "{scheme}" has none: '
                             f"use one of {schemes.fluctuating_names()}")
        self.fluctuations = fluctuations
        self.alpha = check_alpha(alpha)
        self.delta_star0 = float(check_positive("delta_star0", delta_star0))
        if self.delta_star0 >= D_FAR:
            raise ValueError(f"delta_star0 = {delta_star0!r} is outside the allowed range (0, {D_FAR:g})")
        self.scheme_class = schemes.get(scheme)
        self.scheme = scheme
        self.table = table or TransportTable(self.alpha, delta_range=(0.0, D_FAR))
        if self.table.alpha != self.alpha:
            raise ValueError(f"table.alpha = {self.table.alpha!r} must equal alpha = {self.alpha!r}")
        if self.table.density > 0 and not self.scheme_class.dense:
            dense = sorted(k for k, v in schemes.SCHEMES.items() if v.dense)
            raise ValueError(f'table.density = {self.table.density!r}: scheme "{scheme}" is dilute only (density = 0); '
                             f"the Enskog equations (docs/enskog.md) are in the scheme(s) {dense}")
        if self.table.density > 0 and fluctuations is not None:
            raise ValueError(f"table.density = {self.table.density!r}: the stochastic fluxes are those of the "
                             "dilute gas; fluctuations need density = 0 (docs/fluctuations.md)")
        self.kernel_data = self.table.kernel_data
        self.transport = transport.LocalTransport(self.table)
        self.d_max = float(self.kernel_data[0][lookup.D_MAX])   # largest tabulated Delta*
        self.reference = Reference(self.table, self.delta_star0)
        self._per_thread = threading.local()   # what a solve changes (see _local): one solve per thread at once

    # ---------------------------------------------------------------- reference state
    def delta_h(self, s: float) -> float:
        return delta_h(self.reference.x, self.reference.r, self.reference.h, s)

    def homogeneous_rates(self, s: float) -> dict:
        """The coefficients of (2.18)–(2.20) at Delta*_H(s) (for the linear operator; with an Enskog table those of
        docs/enskog.md#linear-equations at the mean density): the fields of :class:`~confgas.theory.Coefficients`
        and ``beta``; NaN outside the table."""
        d_h = self.delta_h(s)
        try:
            c = vars(self.table(d_h)) if math.isfinite(d_h) else None
        except ValueError:   # outside the table
            c = None
        if c is None:
            c = {f: math.nan for f in vars(self.table(self.delta_star0))}
        return {**c, "beta": self.table.factors.beta}

    # ---------------------------------------------------------------- discretisation
    def discretisation(self, grid) -> schemes.Discretisation:
        """The scheme's :class:`~confgas.pde.schemes.Discretisation` on ``grid`` (one per grid)."""
        key = (tuple(grid.shape), tuple(grid.discretization))
        cache = self._local().discretisations
        if key not in cache:
            cache[key] = self.scheme_class(grid, self.transport, workers=self.fft_threads, transforms=self.transforms)
        return cache[key]

    def _local(self):
        """This thread's solve state: its discretisations (they hold work arrays), the right-hand side of
        py-pde's entry point, and the diagnostics of the solve (``last_rhs_failure``: the first unphysical
        stage since the last accepted step; ``last_accepted``: (s, min T~) of the last state that passed
        :meth:`check`). Per thread, so that one model can be solved in several threads at once."""
        local = self._per_thread
        if not hasattr(local, "discretisations"):
            local.discretisations, local.rhs, local.rhs_grid = {}, None, None
            local.last_rhs_failure = local.last_accepted = None
        return local

    @property
    def last_rhs_failure(self):
        return self._local().last_rhs_failure

    @last_rhs_failure.setter
    def last_rhs_failure(self, value):
        self._local().last_rhs_failure = value

    @property
    def last_accepted(self):
        return self._local().last_accepted

    @last_accepted.setter
    def last_accepted(self, value):
        self._local().last_accepted = value

    def symbols(self, grid):
        """(gx, gy, lap, pc): Fourier symbols of the linearised discretisation (rfft2 layout);
        ``pc`` is the FD pressure-coupling term (:func:`confgas.pde.fd.symbols`), zero if spectral."""
        return self.discretisation(grid).symbols()

    def dealias_mask(self, grid):
        """Modes the scheme evolves (all for the finite-volume schemes)."""
        return self.discretisation(grid).mask

    def check_resolved(self, grid, k, what="wavevector"):
        """Return ``k`` (:func:`~confgas.pde.modes.check_wavevector`); ValueError if the scheme
        does not evolve it (spectral: outside the 2/3-dealiased band, so its amplitude is zeroed)."""
        k = check_wavevector(grid, k)
        mask = self.dealias_mask(grid)
        m = [round(float(k[a]) * (b[1] - b[0]) / (2 * math.pi)) for a, b in enumerate(grid.axes_bounds)]
        if not mask[m[0] % grid.shape[0], abs(m[1])]:
            (nx, ny), (dx, dy) = grid.shape, grid.discretization
            kx, ky = 2 * np.pi * np.fft.fftfreq(nx, d=dx), 2 * np.pi * np.fft.rfftfreq(ny, d=dy)
            kx_max, ky_max = np.abs(kx[mask[:, 0] > 0]).max(), np.abs(ky[mask[0, :] > 0]).max()
            raise ValueError(
                f"{what} k = ({k[0]:.6g}, {k[1]:.6g}) is outside the band the {self.scheme} scheme resolves "
                f"on this grid (2/3 dealiasing keeps |k_x| <= {kx_max:.6g}, |k_y| <= {ky_max:.6g}): its "
                "amplitude would be zeroed; use a finer grid, a smaller |k| or another scheme")
        return k

    def project(self, state: FieldCollection) -> FieldCollection:
        """The state as the scheme represents it (band-limited for ``spectral``)."""
        out = state.copy()
        out.data = self.discretisation(state.grid).project(state.data)
        return out

    def _evaluate(self, evaluate, out, t, grid, u):
        """Run ``evaluate(d_h, zeta_h) -> (status, where)`` on the state ``u`` at time ``t``; on an unphysical stage
        keep the first cause in ``last_rhs_failure``, fill ``out`` with NaN and return False."""
        d_h, zeta_h = self.reference.rates(t)
        status, where = evaluate(d_h, zeta_h) if math.isfinite(d_h) else (-1, -1)
        if status == eq.OK:
            return True
        if status != eq.NOT_FINITE or self.last_rhs_failure is None:   # keep the first cause
            self.last_rhs_failure = (status, where, t, grid, self.coldest_cell(u, where, d_h))
        out[...] = math.nan
        return False

    def make_rhs(self, grid):
        """Function ``rhs(u, t) -> du/ds`` on plain arrays (NaN-filled on an unphysical stage)."""
        disc = self.discretisation(grid)

        def rhs(u, t):
            out = np.empty_like(u)
            self._evaluate(lambda d_h, zeta_h: disc.rate(u, out, d_h, zeta_h), out, t, grid, u)
            return out

        return rhs

    def rate_hat(self, disc, u, du_hat, t, out_hat) -> bool:
        """Spectrum of du/ds at time ``t`` into ``out_hat`` (:meth:`Discretisation.rate_hat
        <confgas.pde.schemes.Discretisation.rate_hat>`); False (and NaN) on an unphysical stage."""
        return self._evaluate(lambda d_h, zeta_h: disc.rate_hat(u, du_hat, d_h, zeta_h, out_hat),
                              out_hat, t, disc.grid, u)

    def evolution_rate(self, state, t: float = 0):
        """du/ds as a field (py-pde's numpy backend entry point)."""
        local = self._local()
        if local.rhs_grid is not state.grid:
            local.rhs, local.rhs_grid = self.make_rhs(state.grid), state.grid
        rate = state.copy()
        rate.data = local.rhs(state.data, t)
        return rate

    # ---------------------------------------------------------------- guards
    def make_post_step_hook(self, state, backend="numpy"):
        """Check every accepted step (see module docstring)."""
        grid = state.grid
        prim = np.empty((4, *grid.shape))

        def hook(state_data, t, data):
            self.check(state_data, t, grid, prim)
            self.last_rhs_failure = None   # failures of rejected trial steps are forgotten
            return state_data, data

        return hook, None

    def check(self, u, t, grid, prim=None):
        """Raise :class:`UnphysicalStateError` if ``u`` is unphysical at time ``t``."""
        prim = np.empty((4, *grid.shape)) if prim is None else prim
        status, where = eq.primitives(u, prim)
        if status == eq.OK:
            d_h = self.delta_h(t)
            i = int(np.argmin(prim[3]))
            densest = self.transport.too_dense(prim[0])
            if not (math.isfinite(d_h) and d_h / math.sqrt(prim[3].flat[i]) <= self.d_max):
                status, where = eq.OUT_OF_TABLE, i
            elif densest >= 0:
                status, where = eq.TOO_DENSE, densest
        if status == eq.OK:
            self.last_accepted = (t, float(prim[3].flat[i]))
            return
        if status == eq.NOT_FINITE and self.last_rhs_failure is not None:
            raise self.stage_failure("it propagated into the accepted step")
        cause = eq.CAUSES[status]
        if status == eq.OUT_OF_TABLE:
            cause = self.table_limit_message(self.delta_h(t) / math.sqrt(prim[3].flat[where]), self.delta_h(t),
                                             prim[0].flat[where], prim[0].max())
        elif status == eq.TOO_DENSE:
            cause += (f": phi = {self.transport.phi_h * prim[0].flat[where]:.4g} (n/n_H = {prim[0].flat[where]:.4g}) "
                      f"> {self.transport.closure.phi_max}, the limit of the closure {self.transport.closure.name!r}"
                      "; the cluster is no longer an Enskog gas")
        raise UnphysicalStateError(cause, time=t, where=self.describe_cell(grid, where))

    @staticmethod
    def coldest_cell(u, where, d_h):
        """(local Delta* = Delta*_H/sqrt(T~), N there, largest N) of cell ``where`` of the state
        ``u`` (NaN if unknown)."""
        if where < 0 or not math.isfinite(d_h):
            return math.nan, math.nan, math.nan
        n, m_x, m_y, e = (float(u[f].flat[where]) for f in range(4))
        t_cell = (2 * e - (m_x * m_x + m_y * m_y) / n) / n
        return (d_h / math.sqrt(t_cell) if t_cell > 0 else math.inf), n, float(u[0].max())

    def table_limit_message(self, d_local, d_h, n_local, n_max, stage=None):
        """The cause of a stop on the table limit: the local Delta* reached (N = ``n_local`` there,
        ``n_max`` the densest cell), the limit, what the table leaves out there, whether a
        hydrodynamic cell can get that cold, and what to do
        (docs/theory.md#beyond-d_far-large-delta).  ``stage``: in which time-step
        stage, if not in an accepted step."""
        lim = heating_tail.limits(self.alpha)
        # collisional cooling stops at Delta*_st (the gas heats above it) and adiabatic expansion
        # cools as T ~ n in 2D: starting from the densest cell, a cell reaches at most this Delta*
        reachable = max(self.table.steady.delta_star, d_h) * math.sqrt(n_max / n_local)
        text = (f"{eq.CAUSES[eq.OUT_OF_TABLE]}{f' {stage}' if stage else ''}: local Delta* = {d_local:.4g} "
                f"(Delta*_H = {d_h:.4g}; T/T_H = {(d_h / d_local) ** 2:.3g}, n/n_H = {n_local:.3g} in the coldest "
                f"cell) is beyond the table's limit {self.d_max:g} (d_far = {self.table.d_far:g}). Left out there: "
                f"the Delta injection reheats such a cell within one collision, so it has no hydrodynamics "
                f"(scale separation ends near Delta* = {lim.d_scale_separation:.2f}, the first-Sonine f0 turns "
                f"negative above {lim.d_positive:.2f}); a larger d_far (table=TransportTable(alpha, "
                f"delta_range=(0, d), d_far=d), d < {lim.d_antidamped:.3g}) only moves the limit. Cooling stops at "
                f"Delta*_st and expansion cools as T ~ n, so from the densest cell (n/n_H = {n_max:.3g}) a cell "
                f"gets to Delta* <= {reachable:.3g}: ")
        if d_local > reachable:
            text += ("this temperature is a numerical undershoot (in fast flow T = 2E/n - |w|^2 is a small "
                     "difference of large numbers): use the positivity-preserving scheme 'weno' with solver "
                     "'ssp-rk3-rkl2', a finer grid or a smaller tolerance")
        else:
            text += "the cell may really be this cold (a near vacuum): compare with the MD"
        if stage and self.last_accepted is not None:
            s_ok, t_ok = self.last_accepted
            text += f". The last accepted step (s = {s_ok:.6g}) had T/T_H >= {t_ok:.3g}"
        return text

    def stage_failure(self, context):
        """UnphysicalStateError for the first unphysical right-hand-side stage since the last
        accepted step (``context`` says how the run ended)."""
        status, where, t, grid, coldest = self.last_rhs_failure
        return self.stage_error(status, where, t, grid, coldest, f"in a time-step stage ({context})")

    def stage_error(self, status, where, t, grid, coldest, stage="in a time-step stage"):
        """UnphysicalStateError of a stage that failed with ``status`` at cell ``where`` (``coldest``: its
        :meth:`coldest_cell`): the cause, with the table-limit diagnosis (:meth:`table_limit_message`) where the
        local Delta* left the table."""
        d_local, n_local, n_max = coldest
        cause = f"{eq.CAUSES.get(status, 'Delta*_H beyond the reference trajectory')} {stage}"
        if status == eq.OUT_OF_TABLE and math.isfinite(d_local):
            cause = self.table_limit_message(d_local, self.delta_h(t), n_local, n_max, stage)
        return UnphysicalStateError(cause, time=t,
                                    where=self.describe_cell(grid, where) if where >= 0 else None)

    @staticmethod
    def describe_cell(grid, flat_index):
        i, j = np.unravel_index(int(flat_index), grid.shape)
        x, y = grid.cell_coords[i, j]
        return f"cell ({i}, {j}), position (x, y) = ({x:.6g}, {y:.6g})"

    # ---------------------------------------------------------------- solving
    def solve(self, state, t_range, dt=None, tracker="auto", *, backend="numpy", solver="runge-kutta",
              ret_info=False, **kwargs):
        """py-pde's :meth:`~pde.pdes.base.PDEBase.solve` on the numpy backend (the compiled
        kernels are called from it), after extending the reference trajectory to the end time.
        ``solver``: a registered name (:data:`confgas.pde.solvers.SOLVERS`, checked against the scheme and the
        noise; e.g. ``"imex"``, :mod:`confgas.pde.imex`, options ``tableau``, ``adaptive``, ``tolerance``), or any
        of py-pde's solvers (name or class)."""
        noisy = self.fluctuations is not None
        if isinstance(solver, str) and solver in solvers.ALL_NAMES:
            solver = solvers.get(solvers.solver_for(self.scheme, solver, noisy)).factory()
        elif noisy and solver not in {s.factory() for s in solvers.SOLVERS.values() if s.stochastic}:
            raise ValueError(f'solver = {solver!r} ignores the fluctuations of this model: use a stochastic solver '
                             f'({", ".join(s.name for s in solvers.SOLVERS.values() if s.stochastic)})')
        t_end = t_range if np.isscalar(t_range) else t_range[1]
        self.reference.extend(float(t_end) + 1.0)
        self.last_rhs_failure = None
        self.last_accepted = None
        self._local().rhs_grid = None
        return super().solve(state, t_range, dt, tracker, backend=backend, solver=solver,
                             ret_info=ret_info, **kwargs)
