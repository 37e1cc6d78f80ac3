"""Convergence of the discretisations (measured on mode amplitudes of the RHS and of runs)."""

import numpy as np
import pytest

from confgas.pde import ConfinedGasPDE, initial, make_grid, mode_amplitudes

L = 40.0
K0 = 2 * np.pi / L
MODES = [dict(k=(K0, 0), rho=0.1, w_perp=0.08, theta=0.05j), dict(k=(K0, 2 * K0), w_par=0.06, theta=-0.04)]
PROBES = [(K0, 0), (K0, 2 * K0), (2 * K0, 0), (0, 2 * K0)]


def rhs_modes(scheme, n):
    grid = make_grid([L, L], (n, n))
    u = initial.with_modes(grid, MODES).data
    rate = ConfinedGasPDE(0.9, 1e-3, scheme=scheme).make_rhs(grid)(u, 0.0)
    return np.array([[np.mean(rate[f] * np.exp(-1j * (k[0] * x + k[1] * y))) for f in range(4)]
                     for k in PROBES for x, y in [np.moveaxis(grid.cell_coords, -1, 0)]])


def test_spectral_rhs_converges_faster_than_any_power():
    """Local orders log(e_n/e_m)/log(m/n) beyond 20 (no power law of practical order) and the error reaching
    1e-12 of the RHS scale at 12^2 (measured 6.7e-5, 1.4e-11, 3.5e-14 at 8, 10, 12; local orders 69, 33).  The
    state is given by modes of the primitives (<= 2 k0), not projected: its E holds modes up to 6 k0 along y,
    beyond the Nyquist 4 k0 of 8^2, and the gradients, by the chain rule from the spectra of N, M, E, are those of
    their aliased interpolant there (with the spectral derivatives of the primitives themselves, exact for these
    modes, 5.7e-9; the same from 10^2 on).  Beyond 12^2 the error is at round-off."""
    ref = rhs_modes("spectral", 96)
    ns = [8, 10, 12]
    errors = np.array([np.abs(rhs_modes("spectral", n) - ref).max() for n in ns]) / np.abs(ref).max()
    orders = np.log(errors[:-1] / errors[1:]) / np.log(np.array(ns[1:]) / np.array(ns[:-1]))
    print("spectral errors", errors, "local orders", orders)
    assert errors[-1] < 1e-12
    assert np.all(orders > 20)


@pytest.mark.slow
@pytest.mark.parametrize("scheme, ns, check", [
    ("fd", [16, 32, 64], "order2"),
    ("spectral", [8, 12, 16, 24], "exponential"),
])
def test_solution_converges(scheme, ns, check):
    """Nonlinear run (amplitudes up to 0.1) to s = 20 against spectral 48^2; time error kept
    below 1e-11 by the tolerance.  Measured: FD orders 2.17, 2.06 (16, 32, 64); spectral errors
    3.4e-3, 2.3e-4, 7.1e-6, 9.9e-8 at 8, 12, 16, 24 (local orders 6.6, 12, 10.5: ln e roughly
    linear in n).  Accepted: FD 1.7–2.3; spectral all local orders > 5 and 1e-6 at 24^2."""
    def run(scheme, n):
        pde = ConfinedGasPDE(0.9, 1e-3, scheme=scheme)
        grid = make_grid([L, L], (n, n))
        state = pde.project(initial.with_modes(grid, MODES))
        out = pde.solve(state, 20.0, tracker=None, adaptive=True, tolerance=1e-12)
        return mode_amplitudes(out.data, grid, PROBES)

    ref = run("spectral", 48)
    errors = np.array([np.abs(run(scheme, n) - ref).max() for n in ns])
    orders = np.log(errors[:-1] / errors[1:]) / np.log(np.array(ns[1:]) / np.array(ns[:-1]))
    print(scheme, "errors", errors, "orders", orders)
    if check == "order2":
        assert np.all((orders > 1.7) & (orders < 2.3)), orders
    else:
        assert np.all(orders > 5) and errors[-1] < 1e-6, (errors, orders)
