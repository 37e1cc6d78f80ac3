"""Shared set-up of the PDE tests: seed cases and a runner returning mode amplitudes; the smooth
nonlinear state and the cold rarefaction of the weno/SSP tests."""

import numpy as np
from pde import trackers

from confgas.pde import ConfinedGasPDE, initial, make_grid, mode_amplitudes
from confgas.theory import linear_modes, steady_state

# seed Fig. 3 and Fig. 4 (alpha, Delta*(0), k, amplitudes)
CASES = {
    "fig3": (0.9, 1.0, 0.05, dict(rho=1e-3, w_par=1e-3, w_perp=1e-3, theta=-1e-3)),
    "fig4": (0.9, 1e-3, 0.2, dict(rho=1e-3, w_par=1e-3, w_perp=1e-4, theta=-1e-3)),
}


def run_mode(alpha, delta_star0, k, amps, s, *, scheme="spectral", n=32, solver="runge-kutta", tolerance=1e-10,
             table=None, adaptive=True, **kwargs):
    """Evolve the homogeneous state plus one mode along x; amplitudes (len(s), 4) at times s."""
    pde = ConfinedGasPDE(alpha, delta_star0, scheme=scheme, table=table)
    grid = make_grid([2 * np.pi / k] * 2, (n, n))
    state = pde.project(initial.with_modes(grid, [dict(k=k, **amps)]))
    got = []
    tracker = trackers.CallbackTracker(lambda f, t: got.append(mode_amplitudes(f.data, grid, [k])[0]),
                                       interrupts=s[1] - s[0])
    pde.solve(state, s[-1], tracker=[tracker], solver=solver, adaptive=adaptive, tolerance=tolerance, **kwargs)
    return np.array(got[: len(s)])


def linear_reference(alpha, delta_star0, k, amps, s, table=None):
    m = linear_modes(alpha=alpha, delta_star0=delta_star0, k=k, s=s, **amps, table=table)
    return np.array([m.rho, m.w_par, m.w_perp, m.theta]).T


def relative_error(got, ref):
    """max_s |got - ref| per field, relative to max_s |ref| of that field."""
    return np.abs(got - ref).max(axis=0) / np.abs(ref).max(axis=0)


K0 = 2 * np.pi / 40     # the smooth nonlinear state of test_pde_convergence (box 40 l, amplitudes up to 0.1)
SMOOTH_MODES = [{"k": (K0, 0), "rho": 0.1, "w_perp": 0.08, "theta": 0.05j},
                {"k": (K0, 2 * K0), "w_par": 0.06, "theta": -0.04}]


def smooth_nonlinear_run(scheme, n, solver, s_end=10.0):
    """Mode amplitudes of the smooth nonlinear case of test_pde_convergence (amplitudes up to
    0.1, alpha = 0.9) at s_end on n^2 (tolerance 1e-12 for the adaptive RK45)."""
    pde = ConfinedGasPDE(0.9, 1e-3, scheme=scheme)
    grid = make_grid([40.0, 40.0], (n, n))
    state = pde.project(initial.with_modes(grid, SMOOTH_MODES))
    out = pde.solve(state, s_end, tracker=None, solver=solver, adaptive=True, tolerance=1e-12)
    return mode_amplitudes(out.data, grid, [(K0, 0), (K0, 2 * K0), (2 * K0, 0), (0, 2 * K0)])


def rarefaction(amplitude, temperature):
    """Quasi-1D cold gas (T~ = ``temperature``) streaming apart at +-``amplitude`` from x = 0 (and
    colliding at x = L/2) on 32 x 4 cells, at the steady Delta*_st (constant reference)."""
    pde = ConfinedGasPDE(0.9, steady_state(0.9).delta_star, scheme="weno")
    grid = make_grid([32.0, 4.0], (32, 4))
    x = grid.cell_coords[..., 0]
    zero = np.zeros_like(x)
    wx = -amplitude * np.tanh(4 * np.sin(2 * np.pi * x / 32.0))
    return pde, grid, initial.from_primitives(grid, zero, wx, zero, zero + temperature - 1).data


def temperature(u):
    return 2 * u[3] / u[0] - (u[1] ** 2 + u[2] ** 2) / u[0] ** 2
