"""The solver registry (confgas.pde.solvers): defaults per scheme, refusals by capability, aliases."""

import math

import pytest

from confgas.pde import ConfinedGasPDE, initial, make_grid, solvers
from confgas.pde.noise import Noise


@pytest.mark.parametrize("scheme, noise, default", [("spectral", False, "imex"), ("fd", False, "imex"),
                                                    ("weno", False, "ssp-rk3"), ("fv", False, "runge-kutta"),
                                                    ("spectral", True, "fluctuating")])
def test_default_solver_of_each_scheme(scheme, noise, default):
    """The first registered solver the scheme can run (steps by accuracy where there is a linearisation, the
    positivity-preserving one for weno), the stochastic one with noise."""
    assert solvers.solver_for(scheme, None, noise) == default


@pytest.mark.parametrize("scheme, solver, match", [
    ("fv", "imex", 'use solver "runge-kutta"'), ("spectral", "ssp-rk3", 'use scheme "weno"'),
    ("spectral", "runge-kutta", None), ("spectral", "rk4", "must be one of"), ("spectrall", "runge-kutta", "scheme")])
def test_refusals_name_the_reason_and_the_alternative(scheme, solver, match):
    if match is None:
        assert solvers.solver_for(scheme, solver) == solver
        with pytest.raises(ValueError, match='use solver "fluctuating"'):
            solvers.solver_for(scheme, solver, fluctuations=True)
        return
    with pytest.raises(ValueError, match=match):
        solvers.solver_for(scheme, solver)


def test_py_pde_registry_names_are_aliases_and_the_model_checks_them():
    """A solver's py-pde registry name reaches the same entry; the model applies the same checks to it."""
    assert solvers.get("confgas-ssp-rk3-rkl2").name == "ssp-rk3-rkl2"
    pde = ConfinedGasPDE(0.8, 0.05, scheme="spectral")
    grid = make_grid([10.0, 10.0], (8, 8))
    state = pde.project(initial.with_modes(grid, [dict(k=(2 * math.pi / 10, 0), w_perp=1e-3)]))
    with pytest.raises(ValueError, match='use scheme "weno"'):
        pde.solve(state, 0.1, tracker=None, solver="confgas-ssp-rk3")
    noisy = ConfinedGasPDE(0.8, 0.05, fluctuations=Noise(0.05, seed=1))
    with pytest.raises(ValueError, match='use solver "fluctuating"'):
        noisy.solve(state, 0.1, tracker=None, solver="imex")


@pytest.mark.parametrize("scheme, solver", [("spectral", "imex"), ("weno", "ssp-rk3-rkl2")])
def test_one_model_solved_in_two_threads_at_once_as_one_after_the_other(scheme, solver):
    """A model keeps what a solve changes (its discretisations' work arrays, the right-hand side, the
    failure diagnostics) per thread: two threads solving one ConfinedGasPDE at once, from two states,
    give what two solves one after the other give, bit for bit."""
    import threading

    import numpy as np

    pde = ConfinedGasPDE(0.8, 0.02, scheme=scheme)
    grid = make_grid([20.0, 20.0], [16, 16])
    k = 2 * math.pi / 20.0
    states = [initial.from_primitives(grid, *initial.modes_fields(grid, [dict(k=[k, 0.0], rho=a),
                                                                         dict(k=[0.0, k], w_perp=0.05)]))
              for a in (0.1, 0.2)]

    def solve(state):
        return pde.solve(pde.project(state), 3.0, tracker=None, solver=solver).data

    alone = [solve(s) for s in states]
    together = [None, None]
    threads = [threading.Thread(target=lambda i=i: together.__setitem__(i, solve(states[i]))) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(alone, together, strict=True):
        np.testing.assert_array_equal(a, b)
