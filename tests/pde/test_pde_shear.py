"""The shear mode (3.1)–(3.2) for every time stepper and discretisation (the Dedalus pattern).

A pure transverse wave omega = (0, f(x)) has omega.grad omega = 0 exactly; viscous heating feeds
back only at third order, so at amplitude 1e-3 the nonlinear correction is ~1e-6 relative.
"""

import numpy as np
import pytest
from pde_helpers import relative_error, run_mode

from confgas.pde import schemes, solvers
from confgas.theory import shear_mode

TABLEAUX = ["ars443", "ark3", "ark4", "ext4", "ext5"]
STEPPERS = [("runge-kutta", {}), *(("imex", {"tableau": t}) for t in TABLEAUX)]


@pytest.mark.parametrize("scheme", ["spectral", "fd"])
@pytest.mark.parametrize("solver, options", STEPPERS, ids=["rk45", *TABLEAUX])
def test_shear_mode_closed_form(scheme, solver, options):
    """alpha = 0.8 from Delta*(0) = 0.01, k = 0.5 (> k_perp at late times), s <= 30.  Spectral:
    nonlinear ~1e-6, time error ~ 1e-11 x steps / 1e-3 <~ 3e-6; measured 1.3-1.4e-6 for all
    steppers, accepted 5e-6.  FD 16^2 adds the viscous-symbol error, (k h)^2/12 ~ 0.03 of
    eta k^2 s ~ 1.1; measured 1.34e-2, accepted 2.5e-2, which a missing eta (error O(1)) or a
    wrong rescaling term (Delta* factor ~3) fails."""
    s = np.linspace(0, 30, 16)
    k = 0.5
    got = run_mode(0.8, 0.01, k, dict(w_perp=1e-3), s, scheme=scheme, n=16, solver=solver, tolerance=1e-11,
                   **options)
    ref = 1e-3 * shear_mode(0.8, 0.01, k, s[1:])
    err = relative_error(got[1:, 2:3], ref[:, None])
    assert err < (5e-6 if scheme == "spectral" else 2.5e-2), err


# per scheme: grid and accepted error of the registry test below (measured at amplitude 1e-3, s <= 30):
# spectral exact in space (1.4-1.7e-6, the nonlinear part; fixed-step fluctuating dt = 0.02 adds ~3e-7);
# weno 4th order at k h = 0.39 (2.3-3.4e-4); fd (k h)^2/12 of the viscous symbol (1.34e-2, as above);
# fv MUSCL/minmod 2nd order, 0.32 on 16^2, 0.077 on 32^2 (0.017 on 64^2: order 2.1)
SCHEME_CASES = {"spectral": (16, 5e-6), "weno": (16, 1e-3), "fd": (16, 2.5e-2), "fv": (32, 0.1)}
REGISTERED = [(name, scheme) for name, entry in solvers.SOLVERS.items() for scheme in schemes.SCHEMES
              if solvers.can_run(entry, scheme)]


@pytest.mark.parametrize("solver, scheme", REGISTERED, ids=[f"{a}-{b}" for a, b in REGISTERED])
def test_every_registered_solver_gives_the_shear_mode_on_every_scheme_it_runs(solver, scheme):
    """The Dedalus pattern over the registries: each solver of :data:`confgas.pde.solvers.SOLVERS` on each
    scheme it can run (its capabilities), the shear mode (3.1)–(3.2) within the scheme's error (SCHEME_CASES);
    a new solver or scheme is tested the day it is registered.  Stochastic solvers run the deterministic model
    (no noise) in fixed steps."""
    s = np.linspace(0, 30, 16)
    n, tolerance = SCHEME_CASES[scheme]
    options = dict(dt=0.02, adaptive=False) if solvers.SOLVERS[solver].stochastic else dict(tolerance=1e-11)
    got = run_mode(0.8, 0.01, 0.5, dict(w_perp=1e-3), s, scheme=scheme, n=n, solver=solver, **options)
    err = relative_error(got[1:, 2:3], 1e-3 * shear_mode(0.8, 0.01, 0.5, s[1:])[:, None])
    assert err < tolerance, err
