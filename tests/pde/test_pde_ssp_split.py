"""The operator-split solver ``confgas-ssp-rk3-rkl2`` (:mod:`confgas.pde.ssp`): SSP-RK3 on the
Euler part, RKL2 on the dissipative part, Strang splitting."""

import numpy as np
import pytest
from pde_helpers import K0, rarefaction, smooth_nonlinear_run, temperature

from confgas.pde import ConfinedGasPDE, initial, make_grid, ssp

SPLIT = ssp.solver_class(split=True)


def smooth_final(solver, n=16, s_end=4.0, **kwargs):
    pde = ConfinedGasPDE(0.9, 1e-3, scheme="weno")
    grid = make_grid([40.0, 40.0], (n, n))
    state = initial.with_modes(grid, [{"k": (K0, 0), "rho": 0.1, "w_perp": 0.08}, {"k": (0, K0), "theta": 0.05}])
    return pde.solve(state, s_end, tracker=None, solver=solver, ret_info=True, **kwargs)


def test_split_solver_is_second_order_in_time():
    """Fixed steps dt = 0.2, 0.1, 0.05 to s = 4 on 16^2 against the unsplit scheme with adaptive
    RK45 at tolerance 1e-13 (same grid: the spatial error cancels): Strang splitting and RKL2 are
    second order, so the error falls 4-fold per halving (measured orders 2.0, 2.0; accepted
    1.7-2.3, and below the first-order 1.5 a Lie splitting would give)."""
    ref = smooth_final("runge-kutta", adaptive=True, tolerance=1e-13)[0].data
    errors = np.array([np.abs(smooth_final(SPLIT, adaptive=False, dt=dt)[0].data - ref).max()
                       for dt in (0.2, 0.1, 0.05)])
    orders = np.log2(errors[:-1] / errors[1:])
    print("split errors", errors, "orders", orders)
    assert np.all((orders > 1.7) & (orders < 2.3)), orders


def test_split_solver_keeps_the_accuracy_and_drops_the_diffusive_limit():
    """Smooth nonlinear check to s = 10 against spectral 32^2 (test_pde_weno): the split solver's
    error on 16^2 is below 1/4 of fd's (measured 3.0e-3 against 1.5e-2; ssp-rk3 5.1e-4).  Its
    steps are set by positivity alone (SSP(9,3): six limited Euler steps, dt ~ 3.4 here), so on
    this coarse grid the time error dominates; it falls as dt^2 ~ h^2 (32^2: 6.5e-4, fd 3.3e-3,
    ssp-rk3 1.6e-5), and in the clustering runs it stays far below the grid differences
    (benchmarks/results/bench_weno_speed.md).  On 64^2 (h = 0.625: the diffusive limit
    0.15 h^2/chi of ssp-rk3 is below the advective one) it takes at least 3x fewer steps to s = 1
    (deterministic, the ratio grows as 1/h)."""
    ref = smooth_nonlinear_run("spectral", 32, "runge-kutta")
    err_split = np.abs(smooth_nonlinear_run("weno", 16, SPLIT) - ref).max()
    err_fd = np.abs(smooth_nonlinear_run("fd", 16, "runge-kutta") - ref).max()
    print("16^2 errors: split", err_split, "fd", err_fd)
    assert err_split < err_fd / 4, (err_split, err_fd)
    steps = [smooth_final(solver, n=64, s_end=1.0)[1]["solver"]["steps"] for solver in (SPLIT, "ssp-rk3")]
    print("steps split, ssp-rk3", steps)
    assert 3 * steps[0] <= steps[1], steps


def test_split_solver_keeps_n_and_t_positive_through_a_cold_collision():
    """The Mach-13 rarefaction and collision of test_pde_weno to s = 5: N > 0, T~ > 0, sum N
    conserved to round-off (1e-13 relative; P moves no mass), and the same flow (N from < 0.2 to
    > 3) as with ssp-rk3."""
    pde, grid, u = rarefaction(3.0, 0.05)
    state = initial.from_primitives(grid, *np.zeros((4, *grid.shape)))
    state.data[...] = u
    out = pde.solve(state, 5.0, tracker=None, solver=SPLIT).data
    assert out[0].min() > 0 and temperature(out).min() > 0
    assert abs(out[0].sum() / u[0].sum() - 1) < 1e-13
    assert out[0].min() < 0.2 and out[0].max() > 3


def test_limited_dissipative_step_keeps_t_positive_for_any_step():
    """The fallback of P (confgas.pde.ssp): a cold slab (T~ = 0.01) between hot gas (T~ = 1.5) at
    rest; the plain Euler step of the dissipative part at 50x its forward-Euler limit drives T~
    negative somewhere, the limited one (flux limited against zero) keeps N and T~ > 0 and N
    unchanged (P moves no mass)."""
    from confgas.pde import equations as eq
    from confgas.pde import weno

    pde = ConfinedGasPDE(0.9, 1e-3, scheme="weno")
    grid = make_grid([16.0, 4.0], (16, 4))
    x = grid.cell_coords[..., 0]
    zero = np.zeros_like(x)
    theta = np.where(np.abs(x - 8) < 2, -0.99, 0.5)
    u = initial.from_primitives(grid, zero, zero + 0.1 * np.sin(x), zero, theta).data
    disc = pde.discretisation(grid)
    d_h = pde.delta_h(0.0)
    status, _, _, diffusive = disc.step_bounds(u, d_h, 0.0)
    dt = 50 * ssp.FE_DIFFUSION_NUMBER * diffusive
    rate, out = np.empty_like(u), np.empty_like(u)
    assert disc.dissipative_rate(u, rate, d_h)[0] == eq.OK
    assert temperature(u + dt * rate).min() < 0
    assert disc.positive_euler_step(u, dt, d_h, 0.0, out, weno.DISSIPATIVE)[0] == eq.OK
    assert temperature(out).min() > 0
    assert np.array_equal(out[0], u[0])


def test_split_solver_by_name_through_solve_and_the_scheme_rule():
    """``solver="ssp-rk3-rkl2"`` in ``ConfinedGasPDE.solve`` is the split solver (the same final
    state as its class, bit for bit), and a scheme without a positivity-limited Euler step refuses it
    with a message naming weno."""
    from confgas.pde import solvers

    pde = ConfinedGasPDE(0.8, 0.02, scheme="weno")
    grid = make_grid([2 * np.pi / K0] * 2, (8, 8))
    state = initial.with_modes(grid, [dict(k=K0, rho=0.05)])
    by_name = pde.solve(state, 1.0, tracker=None, solver="ssp-rk3-rkl2")
    by_class = pde.solve(state, 1.0, tracker=None, solver=ssp.solver_class(split=True))
    np.testing.assert_array_equal(by_name.data, by_class.data)
    assert solvers.solver_for("weno", "ssp-rk3-rkl2") == "ssp-rk3-rkl2"
    with pytest.raises(ValueError, match="weno"):
        solvers.solver_for("spectral", "ssp-rk3-rkl2")


def amplification(tableau, z):
    """R(z) of an SSP tableau of confgas.pde.ssp: its stages applied to y' = z y / dt, y(0) = 1."""
    stages, h = tableau
    u = np.ones_like(z)
    current, saved = u, u
    for a_u, a_q, b, save, _ in stages:
        current = a_u * u + a_q * saved + b * (current + h * z * current)
        saved = current if save else saved
    return current


@pytest.mark.parametrize("tableau, order", [(ssp.SSP33, 3), (ssp.SSP93, 3)])
def test_ssp_tableaux_are_convex_third_order_and_stable_at_their_bound(tableau, order):
    """Every stage is a convex combination (coefficients >= 0, summing to 1), the stage times lie
    in [0, 1] and du/ds = 1 advances by dt; R(z) - e^z ~ z^(order + 1) (local error ratio 16 per
    halving, accepted 14-18).  Linear advection by the weno interpolant (upwind-5 with the flux
    correction, symbol on 2000 k h in (0, pi]) at the SSP bound dt (|w| + c)/h = C/2 (C = 1/h, the
    SSP coefficient) stays stable, |R| <= 1; SSP(9,3) is stable to 3.01, so 5 % beyond its bound
    it is not (the check can fail)."""
    stages, h = tableau
    for a_u, a_q, b, _, _ in stages:
        assert min(a_u, a_q, b) >= 0 and abs(a_u + a_q + b - 1) < 1e-15
    y, q = 0.0, 0.0                                    # du/ds = 1 from u = 0: u_new = dt
    for _, a_q, b, save, c in stages:
        assert 0 <= c <= 1
        y = a_q * q + b * (y + h)
        q = y if save else q
    assert abs(y - 1) < 1e-14
    errors = [abs(amplification(tableau, np.array([z]))[0] - np.exp(z)) for z in (-0.1, -0.05)]
    assert 2 ** (order + 1) * 0.875 < errors[0] / errors[1] < 2 ** (order + 1) * 1.125, errors
    theta = np.linspace(1e-3, np.pi, 2000)
    k = np.arange(-2, 3)
    interp = (np.array([3, -20, 90, 60, -5]) / 128 * np.exp(1j * k * theta[:, None])).sum(axis=1)
    symbol = -(1 - np.exp(-1j * theta)) * interp * (26 - 2 * np.cos(theta)) / 24     # h/|w| x du/ds
    bound = 0.5 / h
    assert np.abs(amplification(tableau, bound * symbol)).max() <= 1 + 1e-12
    if tableau is ssp.SSP93:
        assert np.abs(amplification(tableau, 1.05 * bound * symbol)).max() > 1


@pytest.mark.parametrize("solver", [SPLIT, "ssp-rk3"])
def test_a_stage_beyond_the_table_is_retried_with_a_smaller_step(monkeypatch, solver):
    """ssp.RETRIED: one explicit stage reported beyond the transport table (as a cell undershooting in one stage
    does) makes an adaptive run halve that step and go on (one more rejection, the same end state to the
    solver's accuracy); a fixed step is not changed behind the user's back: the run stops naming the cause."""
    from confgas.errors import UnphysicalStateError
    from confgas.pde import equations as eq
    from confgas.pde import weno

    calls = {"n": 0}
    original = weno.WENO.positive_euler_step

    def once_out_of_table(self, u, dt, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 5:       # a stage of an early step
            return eq.OUT_OF_TABLE, 0, abs(dt)
        return original(self, u, dt, *args, **kwargs)

    reference, info_ref = smooth_final(solver, s_end=2.0)
    monkeypatch.setattr(weno.WENO, "positive_euler_step", once_out_of_table)
    retried, info = smooth_final(solver, s_end=2.0)
    assert info["solver"]["rejected"] == info_ref["solver"]["rejected"] + 1
    # the halved step changes the step sequence: the states differ by the time error, ~1e-4 here (the split
    # solver's second order at dt ~ 1: test above), far below the fields' O(0.1) perturbation
    assert np.abs(retried.data - reference.data).max() < 1e-3
    calls["n"] = 0
    with pytest.raises(UnphysicalStateError, match="outside the transport table"):
        smooth_final(solver, s_end=2.0, adaptive=False, dt=0.2)
