"""The compiled right-hand sides against the plain-numpy reference (docs/hydrodynamics.md#nonlinear-equations), and
conservation."""

import numpy as np
import pytest

from confgas.pde import ConfinedGasPDE, initial, make_grid
from confgas.pde import equations as eq
from confgas.pde.fd import BETA
from confgas.pde.spectral import symbols


def spectral_grad(pde, grid):
    spec = pde.discretisation(grid)
    gx, gy, _ = symbols(grid)

    def grad(f):
        f_hat = spec.fft(f)
        return spec.ifft(gx * f_hat), spec.ifft(gy * f_hat)

    return grad, spec


@pytest.mark.parametrize("alpha, d_h, amplitude", [(0.9, 1e-3, 0.05), (0.9, 0.0781695, 0.3), (0.5, 0.7, 0.2)])
def test_spectral_rhs_equals_numpy_reference(alpha, d_h, amplitude):
    """Same physics, same derivatives (the primitives' by the chain rule): agreement to round-off plus the resampled
    coefficient table (error <= RTOL = 1e-10 of each field's scale, else direct lookups), so 1e-9 of the RHS scale.
    Cases: cooling branch, a T range spanning Delta*_st (the finitely smooth join), heating."""
    pde = ConfinedGasPDE(alpha, d_h, scheme="spectral")
    grid = make_grid([40.0, 30.0], (24, 20))
    grad, spec = spectral_grad(pde, grid)
    u = spec.project(initial.random_fields(grid, amplitude, 0.6, seed=3).data)
    got = pde.make_rhs(grid)(u, 0.0)
    ref = spec.ifft(spec.mask * spec.fft(eq.rhs_reference(u, grad, d_h, pde.table, chain_rule=True)))
    assert np.abs(got - ref).max() < 1e-9 * np.abs(ref).max()


def fd_rhs_reference(u, h, d_h, table):
    """Plain-numpy finite-volume right-hand side (the scheme of :mod:`confgas.pde.fd`, written
    with whole-array shifts; the Rhie–Chow face velocity in its defining form)."""
    n = u[0]
    w = [u[1] / n, u[2] / n]
    t = 2 * u[3] / n - w[0] ** 2 - w[1] ** 2
    c = table(d_h / np.sqrt(t))
    zeta_h = float(table(d_h).zeta)
    visc, cond, duf = np.sqrt(t) * c.eta, 0.5 * np.sqrt(t) * c.kappa, 0.5 * t ** 1.5 * c.mu / n
    p = n * t / 2

    def shift(f, a, m=1):                # f at the cell m steps up along axis a
        return np.roll(f, -m, axis=a)

    def central(f, a):
        return (shift(f, a) - shift(f, a, -1)) / (2 * h[a])

    div_c = central(w[0], 0) + central(w[1], 1)
    out = np.array([0 * n, zeta_h / 2 * u[1], zeta_h / 2 * u[2],
                    zeta_h * u[3] - (n * np.sqrt(t) * c.zeta + c.zeta1 * div_c) * n * t / 2])
    for a in (0, 1):
        def face(f):                     # called in this iteration only (so is grad)
            return (f + shift(f, a)) / 2  # noqa: B023

        def grad(f, b):                  # d f/d x_b at the face normal to a
            return (shift(f, a) - f) / h[a] if b == a else face(central(f, b))  # noqa: B023

        nf, wf, tf = face(n), [face(w[0]), face(w[1])], face(t)
        dw = [[grad(w[i], j) for j in (0, 1)] for i in (0, 1)]          # dw[i][j] = d w_i/d x_j
        div = dw[0][0] + dw[1][1]
        stress = [nf * tf / 2 * (a == j) - face(visc) * (dw[a][j] + dw[j][a] - div * (a == j)) for j in (0, 1)]
        c_f = BETA * h[a] / (nf * np.sqrt(tf))
        w_adv = wf[a] - c_f * (grad(p, a) - face(central(p, a)))
        e_f = nf * (tf + wf[0] ** 2 + wf[1] ** 2) / 2
        fluxes = [nf * w_adv, nf * w_adv * wf[0] + stress[0], nf * w_adv * wf[1] + stress[1],
                  e_f * w_adv + stress[0] * wf[0] + stress[1] * wf[1] - face(cond) * grad(t, a)
                  - face(duf) * grad(n, a)]
        for f, flux in enumerate(fluxes):
            out[f] -= (flux - shift(flux, a, -1)) / h[a]
    return out


@pytest.mark.parametrize("alpha, d_h, amplitude", [(0.9, 1e-3, 0.05), (0.9, 0.0781695, 0.3), (0.5, 0.7, 0.2)])
def test_fd_rhs_equals_numpy_reference(alpha, d_h, amplitude):
    """The compiled FD kernel against :func:`fd_rhs_reference` on random fields with content up
    to the grid scale (checkerboards included): same arithmetic up to ordering and the Chebyshev
    interpolation of the coefficients (1e-12), so 1e-9 of the RHS scale, as for the spectral
    kernel; dropping the Rhie–Chow term changes the RHS by ~0.5 of its scale."""
    pde = ConfinedGasPDE(alpha, d_h, scheme="fd")
    grid = make_grid([40.0, 30.0], (24, 20))
    u = initial.random_fields(grid, amplitude, 10.0, seed=3).data
    got = pde.make_rhs(grid)(u, 0.0)
    ref = fd_rhs_reference(u, grid.discretization, d_h, pde.table)
    assert np.abs(got - ref).max() < 1e-9 * np.abs(ref).max()


@pytest.mark.parametrize("scheme", ["fd", "spectral", "fv"])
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


@pytest.mark.parametrize("scheme", ["fd", "spectral", "fv"])
def test_run_conserves_mass_and_scales_momentum(scheme):
    """Over a nonlinear run (random fields, rms 0.1, plus a uniform flow 0.05 so sum M != 0):
    every RK stage conserves sum N, so the run does to round-off (1e-13); sum M follows the
    scalar ODE dM/ds = (zeta*_H/2) M, i.e. M(s)/M(0) = Delta*_H(s)/Delta*_H(0) (docs/theory.md#homogeneous-state), to
    the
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
