"""The high-order shock-capturing scheme ``"weno"`` (:mod:`confgas.pde.weno`) and the
positivity-preserving SSP-RK3 solver ``"ssp-rk3"`` (:mod:`confgas.pde.ssp`)."""

import math

import numpy as np
import pytest
from pde_helpers import (
    CASES,
    K0,
    SMOOTH_MODES,
    linear_reference,
    rarefaction,
    relative_error,
    run_mode,
    smooth_nonlinear_run,
    temperature,
)

from confgas.errors import UnphysicalStateError
from confgas.pde import ConfinedGasPDE, fv, initial, make_grid, weno
from confgas.pde import equations as eq


def test_weno5z_interpolation_is_fifth_order_and_does_not_overshoot_a_step():
    """Smooth data: the error of the face value of sin(x) falls 2^5 = 32-fold per halving of h
    (fifth-order interpolant (3, -20, 90, 60, -5)/128; accepted order > 4.5).  Steps 0 -> 1:
    the value stays within 1e-3 of [0, 1] (the weights go to the smooth stencils), where the
    linear interpolant overshoots (145/128 for 0, 0, 1, 1, 1)."""
    errors = []
    for h in (0.2, 0.1, 0.05):
        x = 0.3 + h * np.arange(-2, 3)
        errors.append(abs(weno.weno5z(*np.sin(x)) - math.sin(0.3 + h / 2)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 4.5), orders
    for values in ([0, 0, 0, 1, 1], [0, 0, 1, 1, 1], [1, 1, 1, 0, 0], [0, 1, 1, 1, 1]):
        assert -1e-3 <= weno.weno5z(*map(float, values)) <= 1 + 1e-3, values
    assert np.dot([3, -20, 90, 60, -5], [0, 0, 1, 1, 1]) / 128 > 1.1


def test_hllc_is_consistent_and_keeps_a_stationary_contact():
    """Equal states: the Euler flux (N w_a, N w_a w + p e_a, (E + p) w_a).  A contact at rest
    (N jumps, p = N T~/2 equal): HLLC resolves it exactly, zero mass and energy flux and momentum
    flux p (the Rusanov flux of fv diffuses it: its mass flux is -(s/2) dN != 0)."""
    n, wx, wy, t = 1.3, 0.4, -0.2, 0.7
    p, e = n * t / 2, n * t / 2 + n * (wx ** 2 + wy ** 2) / 2
    for a, w in ((0, wx), (1, wy)):
        got = weno.hllc(a, n, wx, wy, t, 1.0, 1.0, n, wx, wy, t, 1.0, 1.0)
        expected = [n * w, n * w * wx + p * (a == 0), n * w * wy + p * (a == 1), (e + p) * w]
        assert np.allclose(got, expected, rtol=1e-14, atol=1e-15)
    got = weno.hllc(0, 1.0, 0.0, 0.0, 2.0, 1.0, 1.0, 4.0, 0.0, 0.0, 0.5, 1.0, 1.0)
    assert np.allclose(got, [0.0, 1.0, 0.0, 0.0], atol=1e-14)
    assert abs(fv.rusanov(0, 1.0, 0.0, 0.0, 2.0, 1.0, 1.0, 4.0, 0.0, 0.0, 0.5, 1.0, 1.0)[0]) > 0.1


def test_lax_friedrichs_parts_are_admissible():
    """The lemma the positivity limiter rests on: u -+ F_a(u)/s has N > 0 and internal energy > 0
    for s >= |w_a| + sqrt(T~) (the Rusanov speed), checked on 2000 random states including fast,
    cold ones (|w| up to 20 sqrt(T~)); it fails for s well below it (so the check can fail)."""
    rng = np.random.default_rng(4)
    for n, wx, wy, t in zip(rng.uniform(0.01, 10, 2000), rng.normal(0, 5, 2000), rng.normal(0, 5, 2000),
                            10 ** rng.uniform(-3, 1, 2000)):
        u = np.array([n, n * wx, n * wy, 0.5 * n * (t + wx * wx + wy * wy)])
        for a, w in ((0, wx), (1, wy)):
            f = np.array(eq.flux(a, n, wx, wy, t, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
            s = abs(w) + math.sqrt(t)
            for v in (u - f / s, u + f / s):
                assert v[0] > 0 and v[3] - 0.5 * (v[1] ** 2 + v[2] ** 2) / v[0] > 0
    u = np.array([1.0, 0.0, 0.0, 0.5])                       # at rest, T~ = 1: s >= 1 needed
    f = np.array(eq.flux(0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    v = u - f / 0.4
    assert v[3] - 0.5 * v[1] ** 2 / v[0] < 0


def test_limiter_theta_keeps_the_part_admissible():
    """theta = 1 when the high-order part is admissible; otherwise the largest theta keeping N and
    the internal energy >= EPS: the bisection result is admissible and theta + 1e-9 is not
    (the admissible set is convex, so this is the boundary, to 2^-50)."""
    u = np.array([1.0, 0.0, 0.0, 0.5])
    low = np.zeros(4)
    assert weno.limiter_theta(*u, 1.0, *low, 0.1, 0.0, 0.0, 0.01) == 1.0
    high = np.array([0.0, 0.0, 0.0, -1.0])                     # drains the energy at theta ~ 0.5
    theta = weno.limiter_theta(*u, 1.0, *low, *high)

    def internal(th):
        v = u + th * high
        return v[3] - 0.5 * (v[1] ** 2 + v[2] ** 2) / v[0]

    assert internal(theta) >= 0 and internal(theta + 1e-9) < weno.EPS
    assert abs(theta - 0.5) < 1e-12


def rhs_modes(scheme, n):
    """The smooth nonlinear state of test_pde_convergence (amplitudes up to 0.1) on n^2."""
    grid = make_grid([40.0, 40.0], (n, n))
    u = initial.with_modes(grid, SMOOTH_MODES).data
    return ConfinedGasPDE(0.9, 1e-3, scheme=scheme).make_rhs(grid)(u, 0.0), u


def test_weno_rhs_converges_at_fourth_order_and_conserves():
    """Against the spectral RHS of the same state (exact to round-off on these grids): the
    dissipative fluxes and the flux correction are fourth order, the interpolation fifth.
    Measured errors 1.1e-4, 3.8e-6, 1.8e-7 (16, 32, 64; orders 4.8, 4.4; fd: 2.0).  Accepted:
    orders > 3.5.  Mass and momentum: sum dN/ds = 0, sum dM/ds = (zeta*_H/2) sum M to round-off
    (1e-13 of the flux scale), since the face fluxes telescope."""
    errors = []
    for n in (16, 32, 64):
        got, _ = rhs_modes("weno", n)
        ref, _ = rhs_modes("spectral", n)
        errors.append(np.abs(got - ref).max())
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    print("weno RHS errors", errors, "orders", orders)
    assert np.all(orders > 3.5), orders
    pde = ConfinedGasPDE(0.8, 0.05, scheme="weno")
    grid = make_grid([20.0, 20.0], (16, 16))
    u = initial.random_fields(grid, 0.2, 1.5, seed=5).data
    rate = pde.make_rhs(grid)(u, 0.0)
    scale = np.abs(rate).max() * u[0].size
    assert abs(rate[0].sum()) < 1e-13 * scale
    zeta_h = pde.homogeneous_rates(0.0)["zeta"]
    for a in (1, 2):
        assert abs(rate[a].sum() - zeta_h / 2 * u[a].sum()) < 1e-13 * scale


def test_weno_mode_follows_linear_theory_at_fourth_order():
    """Fig. 4 mode (amplitudes 0.1 x the seed's) on 16^2 and 32^2 (k h = 0.39, 0.20) with SSP-RK3
    against (2.18)–(2.20), as test_pde_fv.  Measured max errors 4.6e-4, 2.7e-5 (order 4.1);
    64^2 gives 3.9e-6, the nonlinear part of this amplitude (~4e-6), not the scheme.  fd on
    64^2: 6.1e-3, fv: 2.7e-2.  Accepted: order > 3 and the 32^2 error below 1e-4 (60x below fd
    on a twice finer grid)."""
    alpha, d0, k, amps = CASES["fig4"]
    amps = {f: 0.1 * a for f, a in amps.items()}
    s = np.linspace(0, 100, 26)
    ref = linear_reference(alpha, d0, k, amps, s)
    errors = np.array([relative_error(run_mode(alpha, d0, k, amps, s, scheme="weno", n=n, solver="ssp-rk3"),
                                      ref).max() for n in (16, 32)])
    order = math.log2(errors[0] / errors[1])
    print("weno Fig. 4 errors", errors, "order", order)
    assert order > 3, errors
    assert errors[-1] < 1e-4, errors


def test_weno_beats_fd_on_the_smooth_nonlinear_check():
    """The nonlinear run to s = 10 against spectral 32^2 (spectrally converged: its error at 24^2
    is 2e-4 of this case's at s = 20, test_pde_convergence).  weno with SSP-RK3 on 16^2 and fd
    on 16^2: measured (s = 20, against spectral 48^2) 5.1e-4 against 1.5e-2, and on 24^2, 32^2
    7.4e-5, 2.0e-5 against 6.1e-3, 3.3e-3.  Accepted: weno's error below 1/5 of fd's."""
    ref = smooth_nonlinear_run("spectral", 32, "runge-kutta")
    err_weno = np.abs(smooth_nonlinear_run("weno", 16, "ssp-rk3") - ref).max()
    err_fd = np.abs(smooth_nonlinear_run("fd", 16, "runge-kutta") - ref).max()
    print("smooth nonlinear 16^2: weno", err_weno, "fd", err_fd)
    assert err_weno < err_fd / 5, (err_weno, err_fd)


def test_ssp_rk3_is_third_order_in_time():
    """Fixed steps dt = 0.2, 0.1, 0.05 to s = 4 on 16^2 against the same scheme with adaptive
    RK45 at tolerance 1e-13 (same grid: the spatial error cancels): the error falls 2^3 = 8-fold
    per halving (Shu–Osher SSP-RK3; accepted orders 2.7–3.3)."""
    def final(solver, **kwargs):
        pde = ConfinedGasPDE(0.9, 1e-3, scheme="weno")
        grid = make_grid([40.0, 40.0], (16, 16))
        state = initial.with_modes(grid, [{"k": (K0, 0), "rho": 0.1, "w_perp": 0.08}, {"k": (0, K0), "theta": 0.05}])
        return pde.solve(state, 4.0, tracker=None, solver=solver, **kwargs).data

    ref = final("runge-kutta", adaptive=True, tolerance=1e-13)
    errors = np.array([np.abs(final("ssp-rk3", adaptive=False, dt=dt) - ref).max() for dt in (0.2, 0.1, 0.05)])
    orders = np.log2(errors[:-1] / errors[1:])
    print("ssp-rk3 errors", errors, "orders", orders)
    assert np.all((orders > 2.7) & (orders < 3.3)), orders


@pytest.mark.parametrize("amplitude, t0", [(5.0, 0.02), (8.0, 0.01)])
def test_positive_euler_step_keeps_t_positive_where_the_plain_step_does_not(amplitude, t0):
    """Mach 35 and 80 streams: at the bound of the time-step condition the plain step u + dt du/ds
    drives T~ negative (measured min -0.10, -0.33) while the limited step keeps N > 0 and T~ > 0
    (min T~ 0.020, 0.010: the guarantee, not a tuned outcome); twice the bound is refused."""
    pde, grid, u = rarefaction(amplitude, t0)
    disc = pde.discretisation(grid)
    d_h, zeta_h = pde.reference.rates(0.0)
    rate, out = np.empty_like(u), np.empty_like(u)
    status, _, bound = disc.positive_euler_step(u, -1.0, d_h, zeta_h, out)   # dt = the bound
    assert status == eq.OK
    assert out[0].min() > 0 and temperature(out).min() > 0
    disc.rate(u, rate, d_h, zeta_h)
    assert temperature(u + bound * rate).min() < 0
    assert disc.positive_euler_step(u, 2 * bound, d_h, zeta_h, out)[0] == weno.STEP_TOO_LARGE


def test_ssp_run_through_a_cold_rarefaction_and_collision():
    """Mach-13 streams (amplitude 3, T~ = 0.05) to s = 5 with adaptive SSP-RK3: a near-vacuum
    opens at x = 0 and a shock pair forms at x = L/2; the run completes with N > 0 and T~ > 0
    and conserves sum N to round-off (1e-13 relative).  Measured: N from 0.069 to 9.9, T~ >= 0.42,
    161 steps.  (At Mach 35, T~ = 0.02, the limiter keeps T~ > 0 but a cell in the collision
    undershoots to T~ = 1.5e-3, local Delta* beyond the table, and the run stops there.)"""
    pde, grid, u = rarefaction(3.0, 0.05)
    state = initial.from_primitives(grid, *np.zeros((4, *grid.shape)))
    state.data[...] = u
    out = pde.solve(state, 5.0, tracker=None, solver="ssp-rk3").data
    assert out[0].min() > 0 and temperature(out).min() > 0
    assert abs(out[0].sum() / u[0].sum() - 1) < 1e-13
    assert out[0].min() < 0.2 and out[0].max() > 3     # the rarefaction and the collision happened


def test_ssp_solver_refuses_bad_input():
    """ssp-rk3 needs the weno scheme's limited Euler step; cfl in (0, 1]; a fixed dt that violates
    the time-step condition stops with a ValueError naming dt."""
    grid = make_grid([10.0, 10.0], (8, 8))
    state = initial.with_modes(grid, [{"k": (2 * np.pi / 10, 0), "rho": 1e-3}])
    with pytest.raises(ValueError, match="weno"):
        ConfinedGasPDE(0.9, 1e-3, scheme="fd").solve(state, 1.0, tracker=None, solver="ssp-rk3")
    pde = ConfinedGasPDE(0.9, 1e-3, scheme="weno")
    with pytest.raises(ValueError, match="cfl"):
        pde.solve(state, 1.0, tracker=None, solver="ssp-rk3", cfl=1.5)
    with pytest.raises(ValueError, match="dt = 5"):
        pde.solve(state, 10.0, tracker=None, solver="ssp-rk3", adaptive=False, dt=5.0)


def test_weno_rejects_imex():
    """The limited scheme has no Fourier symbols (its linearisation is state dependent)."""
    grid = make_grid([10.0, 10.0], (8, 8))
    state = initial.with_modes(grid, [{"k": (2 * np.pi / 10, 0), "rho": 1e-3}])
    with pytest.raises(ValueError, match="imex"):
        ConfinedGasPDE(0.9, 1e-3, scheme="weno").solve(state, 1.0, tracker=None, solver="imex")


@pytest.mark.slow
def test_weno_runs_the_cooling_clustering_case_spectral_cannot(tmp_path):
    """alpha = 0.7, Delta*(0) = 1e-3 (cooling), box 20 l, 64^2, a density mode along x and a shear
    mode along y of amplitude 0.2: the spectral scheme stops at s ~ 12-14 (the step control gives
    up on NaN stages: supersonic shear flow, |w| ~ 6, shocklets); weno + SSP-RK3 runs to s = 40
    (measured: 19429 steps, 404 s on the shared 2-core machine, no rejected step).  Its min T~ stays
    >= 0.78 and the local Delta* <= 0.22 throughout while clusters reach N = 19.9 at |w| = 18.5: the
    spectral stop is numerical, not a cold cluster beyond the table."""
    from confgas.pde.run import run
    pde = ConfinedGasPDE(0.7, 1e-3, scheme="spectral")
    grid = make_grid([20.0, 20.0], (64, 64))
    k = 2 * math.pi / 20
    modes = [{"k": (k, 0), "rho": 0.2}, {"k": (0, k), "w_perp": 0.2}]
    with pytest.raises(UnphysicalStateError):
        run(pde, pde.project(initial.with_modes(grid, modes)), 40.0, tmp_path / "spectral.h5", solver="runge-kutta",
            tolerance=1e-7, progress=False)
    pde = ConfinedGasPDE(0.7, 1e-3, scheme="weno")
    out = pde.solve(initial.with_modes(grid, modes), 40.0, tracker=None, solver="ssp-rk3").data
    assert out[0].min() > 0 and temperature(out).min() > 0.5
    assert out[0].max() > 5


