"""The compiled right-hand sides against the plain-numpy reference (EQ §7), and conservation."""

import numpy as np
import pytest

from confgas.pde import ConfinedGasPDE, initial, make_grid
from confgas.pde import equations as eq
from confgas.pde.spectral import SpectralRHS, wavenumbers


def spectral_grad(grid):
    kx, ky = wavenumbers(grid)
    spec = SpectralRHS(grid)

    def grad(f):
        f_hat = spec.fft(f)
        return spec.ifft(spec.gx * f_hat), spec.ifft(spec.gy * f_hat)

    return grad, spec


@pytest.mark.parametrize("alpha, d_h, amplitude", [(0.9, 1e-3, 0.05), (0.9, 0.0781695, 0.3), (0.5, 0.7, 0.2)])
def test_spectral_rhs_equals_numpy_reference(alpha, d_h, amplitude):
    """Same physics, same derivatives: agreement to round-off plus the Chebyshev coefficient
    interpolation (converged to 1e-12 or replaced by direct lookups), so 1e-9 of the RHS scale.
    Cases: cooling branch, a T range spanning Delta*_st (the finitely smooth join), heating."""
    pde = ConfinedGasPDE(alpha, d_h, scheme="spectral")
    grid = make_grid([40.0, 30.0], (24, 20))
    grad, spec = spectral_grad(grid)
    u = spec.project(initial.random_fields(grid, amplitude, 0.6, seed=3).data)
    got = pde.make_rhs(grid)(u, 0.0)
    ref = spec.ifft(spec.mask * spec.fft(eq.rhs_reference(u, grad, d_h, pde.table)))
    assert np.abs(got - ref).max() < 1e-9 * np.abs(ref).max()


@pytest.mark.parametrize("scheme", ["fd", "spectral"])
def test_discretisation_conserves_mass_and_momentum(scheme):
    """sum dN/ds = 0 and sum dM/ds = (zeta*_H/2) sum M to round-off (1e-13 of the flux scale):
    conservative fluxes telescope on the periodic grid."""
    pde = ConfinedGasPDE(0.8, 0.05, scheme=scheme)
    grid = make_grid([20.0, 20.0], (16, 16))
    u = pde.project(initial.random_fields(grid, 0.2, 1.5, seed=5)).data
    rate = pde.make_rhs(grid)(u, 0.0)
    zeta_h = pde.homogeneous_rates(0.0)["zeta"]
    scale = np.abs(rate).max() * u[0].size
    assert abs(rate[0].sum()) < 1e-13 * scale
    for a in (1, 2):
        assert abs(rate[a].sum() - zeta_h / 2 * u[a].sum()) < 1e-13 * scale


def test_fd_rhs_converges_at_second_order():
    """FD against the spectral reference of the same smooth state: error ratio 4 per halving of
    h for a 2nd-order scheme; accepted observed orders 1.8–2.2."""
    errors = []
    for n in (16, 32, 64):
        grid = make_grid([40.0, 40.0], (n, n))
        modes = [dict(k=(2 * np.pi / 40, 0), rho=0.05, w_perp=0.05, theta=0.03j),
                 dict(k=(2 * np.pi / 40, 4 * np.pi / 40), w_par=0.04, theta=-0.02)]
        u = initial.with_modes(grid, modes).data
        fd = ConfinedGasPDE(0.9, 1e-3, scheme="fd").make_rhs(grid)(u, 0.0)
        sp = ConfinedGasPDE(0.9, 1e-3, scheme="spectral").make_rhs(grid)(u, 0.0)
        errors.append(np.abs(fd - sp).max())
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    print("observed FD orders", orders)
    assert np.all((orders > 1.8) & (orders < 2.2)), orders


@pytest.mark.parametrize("scheme", ["fd", "spectral"])
def test_run_conserves_mass_and_scales_momentum(scheme):
    """Over a nonlinear run (random fields, rms 0.1, plus a uniform flow 0.05 so sum M != 0):
    every RK stage conserves sum N, so the run does to round-off (1e-13); sum M follows the
    scalar ODE dM/ds = (zeta*_H/2) M, i.e. M(s)/M(0) = Delta*_H(s)/Delta*_H(0) (EQ §2), to the
    step tolerance (1e-10 absolute; accepted 1e-8 relative)."""
    pde = ConfinedGasPDE(0.8, 0.01, scheme=scheme)
    grid = make_grid([20.0, 20.0], (16, 16))
    rho, wx, wy, theta = initial.random_primitives(grid, 0.1, 1.0, seed=11)
    state = pde.project(initial.from_primitives(grid, rho, wx + 0.05, wy, theta))
    out = pde.solve(state, 10.0, tracker=None, adaptive=True, tolerance=1e-10)
    n0, n1 = state.data[0].sum(), out.data[0].sum()
    m0, m1 = state.data[1].sum(), out.data[1].sum()
    assert abs(n1 / n0 - 1) < 1e-13
    assert abs(m1 / m0 / (pde.delta_h(10.0) / 0.01) - 1) < 1e-8
    assert pde.delta_h(10.0) / 0.01 > 1.5     # the momentum factor is far from 1
