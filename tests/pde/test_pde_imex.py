"""The IMEX schemes have their design order, are stable far beyond the explicit limit, and their
implicit operator is the linearisation of each discretisation."""

import numpy as np
import pytest
import scipy.fft as sfft

from confgas.pde import ConfinedGasPDE, imex, initial, make_grid, mode_amplitudes

K = 0.2
MODE = dict(k=K, rho=1e-2, w_par=1e-2, w_perp=1e-3, theta=-1e-2)


def final_modes(solver, **kwargs):
    pde = ConfinedGasPDE(0.9, 1e-3)
    grid = make_grid([2 * np.pi / K] * 2, (16, 16))
    out = pde.solve(pde.project(initial.with_modes(grid, [MODE])), 16.0, tracker=None, solver=solver, **kwargs)
    return mode_amplitudes(out.data, grid, [(K, 0), (2 * K, 0)])


@pytest.mark.parametrize("tableau, order", [("ars222", 2), ("ars443", 3)])
def test_imex_order(tableau, order):
    """Fixed steps dt = 2, 1, 0.5 (lambda dt up to ~1) on a nonlinear mode (amplitude 1e-2, so
    the explicit part matters too) against RK45 at tolerance 1e-13: observed orders within 0.4
    of the design order (the nonlinear 2k harmonic included)."""
    ref = final_modes("runge-kutta", adaptive=True, tolerance=1e-13)
    errors = [np.abs(final_modes("imex", dt=dt, adaptive=False, tableau=tableau) - ref).max() for dt in (2.0, 1.0, 0.5)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    print(tableau, "errors", errors, "orders", orders)
    assert np.all(np.abs(orders - order) < 0.4), orders


def test_imex_stable_at_100x_the_explicit_step():
    """k = 2 on 32^2: explicit RK needs dt ~ 0.01 (measured mean 0.0094); IMEX with dt = 1 stays
    bounded and close to the linear decay (error < 1 % of the amplitude)."""
    from confgas.theory import linear_modes
    k = 2.0
    pde = ConfinedGasPDE(0.9, 1e-3)
    grid = make_grid([2 * np.pi / k] * 2, (32, 32))
    amps = dict(rho=1e-5, w_par=1e-5, w_perp=1e-5, theta=-1e-5)
    out = pde.solve(pde.project(initial.with_modes(grid, [dict(k=k, **amps)])), 20.0, tracker=None,
                    solver="imex", dt=1.0, adaptive=False)
    m = linear_modes(alpha=0.9, delta_star0=1e-3, k=k, s=[0.0, 20.0], **amps)
    ref = np.array([m.rho[-1], m.w_par[-1], m.w_perp[-1], m.theta[-1]])
    assert np.abs(mode_amplitudes(out.data, grid, [(k, 0)])[0] - ref).max() < 1e-2 * 1e-5


@pytest.mark.parametrize("scheme", ["fd", "spectral"])
def test_implicit_operator_is_the_linearised_rhs(scheme):
    """The IMEX block L (the scheme's symbols, incl. the FD Rhie–Chow term) applied to a random
    perturbation with content up to the grid scale equals the central difference
    [F(u_H + e v) - F(u_H - e v)]/(2 e) of the compiled RHS: error O(e^2) ~ 1e-8 plus round-off
    1e-16/e = 1e-12 of the scale (measured 3.7e-9 fd, 1.4e-9 spectral); accepted 1e-7.  With the
    FD pc term dropped the mismatch is 0.48."""
    pde = ConfinedGasPDE(0.9, 1e-3, scheme=scheme)
    grid = make_grid([20.0, 15.0], (16, 12))
    v = pde.project(initial.random_fields(grid, 0.3, 10.0, seed=7)).data - imex.U_H[:, None, None]
    rhs = pde.make_rhs(grid)
    e = 1e-4
    u_h = np.broadcast_to(imex.U_H[:, None, None], v.shape)

    def fft(f):
        return sfft.rfft2(f, axes=(-2, -1))

    want = fft((rhs(u_h + e * v, 0.0) - rhs(u_h - e * v, 0.0)) / (2 * e))
    x, lx = np.empty_like(want), np.empty_like(want)
    imex.implicit_stage(fft(v), *imex.operator_symbols(pde, grid), imex.operator_rates(pde, 0.0), 0.0, x, lx)
    assert np.abs(lx - want).max() < 1e-7 * np.abs(want).max()
