"""The time steppers of the PDE: a registry of :class:`Solver` entries (name -> factory + capabilities), read by
the model (:meth:`~confgas.pde.model.ConfinedGasPDE.solve`), the runs (:mod:`.run`), the scene schema and the
comparisons.

A solver needs of the discretisation (:mod:`.schemes`) what its capabilities say: ``linearised`` (its Fourier
symbols: the implicit part of the IMEX and stochastic solvers), ``positive`` (a positivity-limited Euler step:
the SSP solvers of the ``weno`` scheme); ``stochastic`` solvers are the only ones of a model with
``fluctuations``.  The default of a scheme is the first registered solver marked ``default`` it can run
(``imex``, then ``ssp-rk3``, then ``runge-kutta``), or with noise the first stochastic one (``ssp-rk3-rkl2``
for weno, ``fluctuating`` for spectral).  Register a new one with
:func:`register`; its factory returns a py-pde solver class (or the name of one of py-pde's own), created on
first use so that importing confgas leaves py-pde's own registry unchanged.
"""

from collections.abc import Callable
from dataclasses import dataclass

from . import fluctuating, imex, schemes, ssp


@dataclass(frozen=True)
class Solver:
    """A registered time stepper.

    Attributes:
        name: the name scenes and :meth:`~confgas.pde.model.ConfinedGasPDE.solve` use.
        factory: returns the py-pde solver class, or a py-pde solver name.
        aliases: other names it answers to (its py-pde registry name).
        linearised: needs a scheme with Fourier symbols.
        positive: needs a scheme with a positivity-limited Euler step.
        stochastic: solves the stochastic equations too (the only kind for a model with ``fluctuations``).
        fixed_steps: takes fixed steps only with noise (a scene with noise then defaults to ``adaptive = false``).
        default: may be chosen as a scheme's default.
        doc: one line for the scene reference.
    """

    name: str
    factory: Callable[[], object]
    aliases: tuple = ()
    linearised: bool = False
    positive: bool = False
    stochastic: bool = False
    fixed_steps: bool = False
    default: bool = True
    doc: str = ""


SOLVERS: dict[str, Solver] = {}


def register(solver: Solver) -> Solver:
    """Make ``solver`` available by its name (and aliases)."""
    SOLVERS[solver.name] = solver
    return solver


register(Solver("imex", imex.solver_class, (imex.SOLVER_NAME,), linearised=True,
                doc="Fourier-space IMEX Runge-Kutta, adaptive (default with a linearisation: spectral, fd)"))
register(Solver("ssp-rk3", lambda: ssp.solver_class(), (ssp.SOLVER_NAME,), positive=True,
                doc="positivity-preserving SSP-RK3 (default for weno; step from its time-step condition)"))
register(Solver("runge-kutta", lambda: "runge-kutta", doc="py-pde's adaptive RK45 (the only one for fv)"))
register(Solver("ssp-rk3-rkl2", lambda: ssp.solver_class(split=True), (ssp.SPLIT_SOLVER_NAME,), positive=True,
                stochastic=True, default=False,
                doc="weno: Strang split, RKL2 super-time-stepped dissipation, no diffusive step limit; 2nd order in "
                    "time, ~16x faster in the clustering regime; with noise: limited face noise (positive)"))
register(Solver("fluctuating", fluctuating.solver_class, (fluctuating.SOLVER_NAME,), linearised=True,
                stochastic=True, fixed_steps=True, default=False,
                doc="spectral: the stochastic equations (noise), Crank-Nicolson/Heun, fixed dt"))
NAMES = tuple(SOLVERS)
ALL_NAMES = NAMES + tuple(a for s in SOLVERS.values() for a in s.aliases)   # names and py-pde registry names


def get(name) -> Solver:
    """The registered solver called ``name`` (or by an alias); ValueError naming the registered ones."""
    for solver in SOLVERS.values():
        if name == solver.name or name in solver.aliases:
            return solver
    raise ValueError(f"solver = {name!r} must be one of {NAMES}")


def can_run(solver: Solver, scheme) -> bool:
    """Whether the scheme (a name) has what ``solver`` needs."""
    cls = schemes.get(scheme)
    return (cls.linearised or not solver.linearised) and (hasattr(cls, "positive_euler_step") or not solver.positive)


def solver_for(scheme, solver=None, fluctuations=False) -> str:
    """``solver`` checked against ``scheme`` and the noise (ValueError naming the reason and the alternative), or
    the scheme's default (module docstring); returns the registered name."""
    if not schemes.get(scheme).fluctuating and fluctuations:   # (an unknown scheme is refused whatever the solver)
        raise ValueError(f'scheme "{scheme}" has no stochastic fluxes: use one of {schemes.fluctuating_names()}')
    if solver is None:
        chosen = next((s.name for s in SOLVERS.values()
                       if (s.stochastic if fluctuations else s.default) and can_run(s, scheme)), None)
        if chosen is None:
            raise ValueError(f'no registered solver runs scheme "{scheme}"{" with noise" if fluctuations else ""}; '
                             f"solvers: {NAMES}")
        return chosen
    entry = get(solver)
    if fluctuations and not entry.stochastic:
        raise ValueError(f'solver = {solver!r} ignores the noise of this model: use solver '
                         f'"{solver_for(scheme, None, True)}"')
    if entry.linearised and not schemes.get(scheme).linearised:
        raise ValueError(f'solver "{entry.name}" needs the linearised scheme as its implicit part; scheme '
                         f'"{scheme}" has none (its linearisation is state dependent): use solver "runge-kutta"')
    if entry.positive and not can_run(entry, scheme):
        raise ValueError(f'solver "{entry.name}" needs a positivity-limited Euler step; scheme "{scheme}" has none: '
                         'use scheme "weno"')
    return entry.name
