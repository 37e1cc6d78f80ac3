"""Shared set-up of the PDE tests: seed cases and a runner returning mode amplitudes."""

import numpy as np
from pde import trackers

from confgas.pde import ConfinedGasPDE, initial, make_grid, mode_amplitudes
from confgas.theory import linear_modes

# seed Fig. 3 and Fig. 4 (alpha, Delta*(0), k, amplitudes)
CASES = {
    "fig3": (0.9, 1.0, 0.05, dict(rho=1e-3, w_par=1e-3, w_perp=1e-3, theta=-1e-3)),
    "fig4": (0.9, 1e-3, 0.2, dict(rho=1e-3, w_par=1e-3, w_perp=1e-4, theta=-1e-3)),
}


def run_mode(alpha, delta_star0, k, amps, s, *, scheme="spectral", n=32, solver="runge-kutta", tolerance=1e-10,
             **kwargs):
    """Evolve the homogeneous state plus one mode along x; amplitudes (len(s), 4) at times s."""
    pde = ConfinedGasPDE(alpha, delta_star0, scheme=scheme)
    grid = make_grid([2 * np.pi / k] * 2, (n, n))
    state = pde.project(initial.with_modes(grid, [dict(k=k, **amps)]))
    got = []
    tracker = trackers.CallbackTracker(lambda f, t: got.append(mode_amplitudes(f.data, grid, [k])[0]),
                                       interrupts=s[1] - s[0])
    pde.solve(state, s[-1], tracker=[tracker], solver=solver, adaptive=True, tolerance=tolerance, **kwargs)
    return np.array(got[: len(s)])


def linear_reference(alpha, delta_star0, k, amps, s):
    m = linear_modes(alpha=alpha, delta_star0=delta_star0, k=k, s=s, **amps)
    return np.array([m.rho, m.w_par, m.w_perp, m.theta]).T


def relative_error(got, ref):
    """max_s |got - ref| per field, relative to max_s |ref| of that field."""
    return np.abs(got - ref).max(axis=0) / np.abs(ref).max(axis=0)
