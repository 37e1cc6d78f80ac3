"""The IMEX tableaux have their design orders, the solver its measured temporal order and error
control, its implicit operator is the linearisation of each discretisation, and the bounded
implicit operator keeps large steps stable in strongly nonlinear states."""

import dataclasses
import subprocess
import sys

import numpy as np
import pytest

from confgas.pde import ConfinedGasPDE, imex, initial, make_grid, mode_amplitudes, transport

K = 0.2
MODE = dict(k=K, rho=1e-2, w_par=1e-2, w_perp=1e-3, theta=-1e-2)
METHODS = sorted(imex.TABLEAUX)                                  # tableaux and extrapolations
TABLEAUX = [n for n in METHODS if isinstance(imex.TABLEAUX[n], imex.Tableau)]


def order_conditions(b, a, c, order):
    """Residuals of the classical order conditions up to ``order`` (Butcher trees to order 4)."""
    res = [b.sum() - 1, b @ c - 1 / 2]
    if order >= 3:
        res += [b @ c ** 2 - 1 / 3, b @ a @ c - 1 / 6]
    if order >= 4:
        res += [b @ c ** 3 - 1 / 4, b @ (c * (a @ c)) - 1 / 8, b @ a @ c ** 2 - 1 / 12, b @ a @ a @ c - 1 / 24]
    return np.abs(res).max()


@pytest.mark.parametrize("name", TABLEAUX)
def test_tableau_order_conditions(name):
    """Independent check of the transcribed coefficients: each part (and the embedded weights)
    meets the order conditions of its design order to the precision of the published rationals
    (1e-12), the coupling conditions b_E A_I c = b_I A_E c = 1/6 of order 3 hold, and c_E = c_I."""
    t = imex.TABLEAUX[name]
    b_ex, b_im = t.weights()
    c = t.c
    assert np.allclose(t.a_im.sum(axis=1), c, atol=1e-12)
    for b, a in ((b_ex, t.a_ex), (b_im, t.a_im)):
        assert order_conditions(b, a, c, t.order) < 1e-12
    for b, e, a in ((b_ex, t.e_ex, t.a_ex), (b_im, t.e_im, t.a_im)):
        assert order_conditions(b - e, a, c, t.embedded_order) < 1e-12
    assert abs(b_ex @ t.a_im @ c - 1 / 6) < 1e-12 and abs(b_im @ t.a_ex @ c - 1 / 6) < 1e-12


def amplification(t, z_ex, z_im):
    """Stability function of method ``t`` for y' = (z_ex + z_im) y, explicit + implicit parts; for
    an extrapolation, the weights c_j of T_KK = sum c_j T_j1 solve sum_j c_j n_j^-p = delta_p0
    (p < K: the IMEX Euler error expands in powers of h = dt/n_j), T_j1 = R_Euler(dt/n_j)^n_j."""
    if isinstance(t, imex.Extrapolation):
        n = np.array(t.substeps, dtype=float)
        c = np.linalg.solve(n[None, :] ** -np.arange(len(n))[:, None], np.eye(len(n))[0])
        return c @ (((1 + z_ex / n) / (1 - z_im / n)) ** n)
    m = np.eye(t.stages) - z_ex * t.a_ex - z_im * t.a_im
    y = np.linalg.solve(m, np.ones(t.stages))
    if t.b_ex is None:
        return y[-1]
    b_ex, b_im = t.weights()
    return 1 + (z_ex * b_ex + z_im * b_im) @ y


def test_add_and_subtract_stability_of_ars443_and_not_of_ark4():
    """The module docstring's claims: implicit -z, explicit (1 - r) z (r = nu/nu0): ARS(4,4,3) has
    |R| <= 1 on z in [1e-3, 1e7] for r in [0.001, 1.8] (so r_max = 1.5 leaves a margin); without
    a bound (r = 2.5: local coefficients 2.5x the implicit ones) it is unstable beyond z ~ 2.7;
    ARK4(3)6L is stable up to z = 800 for r in [1, r_max = 1.1] but unstable at large z even for
    r = 0.8 or 1.2."""
    z = np.logspace(-3, 7, 600)
    ars, ark = imex.TABLEAUX["ars443"], imex.TABLEAUX["ark4"]
    for r in (0.001, 0.1, 0.5, 0.9, 1.0, 1.5, 1.8):
        assert max(abs(amplification(ars, (1 - r) * v, -v)) for v in z) <= 1 + 1e-12, r
    assert abs(amplification(ars, (1 - 2.5) * 10.0, -10.0)) > 1
    for r in (1.0, 1.05, ark.r_max):
        assert max(abs(amplification(ark, (1 - r) * v, -v)) for v in z[z < 800]) <= 1 + 1e-12, r
    for r in (0.8, 1.2):
        assert abs(amplification(ark, (1 - r) * 1e4, -1e4)) > 1


@pytest.mark.parametrize("name, r_unstable", [("ext4", 1.35), ("ext5", 1.3)])
def test_add_and_subtract_stability_of_the_extrapolations(name, r_unstable):
    """The docstring's claims for the extrapolated IMEX Euler: |R| <= 1 on z in [1e-3, 1e7] for r
    in [0.001, r_max] and a little beyond (ext4 to 1.3, ext5 to 1.25), unstable at large z
    beyond that."""
    t = imex.TABLEAUX[name]
    z = np.logspace(-3, 7, 600)
    for r in (0.001, 0.1, 0.5, 0.9, 1.0, t.r_max, r_unstable - 0.05):
        assert max(abs(amplification(t, (1 - r) * v, -v)) for v in z) <= 1 + 1e-12, r
    assert max(abs(amplification(t, (1 - r_unstable) * v, -v)) for v in z) > 1.1


def final_modes(solver, **kwargs):
    pde = ConfinedGasPDE(0.9, 1e-3)
    grid = make_grid([2 * np.pi / K] * 2, (16, 16))
    out, info = pde.solve(pde.project(initial.with_modes(grid, [MODE])), 16.0, tracker=None, solver=solver,
                          ret_info=True, **kwargs)
    return mode_amplitudes(out.data, grid, [(K, 0), (2 * K, 0)]), info["solver"]


@pytest.fixture(scope="module")
def rk_reference():
    return final_modes("runge-kutta", adaptive=True, tolerance=1e-13)[0]


@pytest.mark.parametrize("name", METHODS)
def test_imex_order(name):
    """Fixed steps dt = 2, 1, 0.5, 0.25 (lambda dt up to ~1) on a nonlinear mode (amplitude 1e-2,
    so the explicit part matters too; the 2k harmonic included): the observed order from the
    differences of successive solutions (self-convergence: an RK45 reference at tolerance 1e-13
    is ~1e-12 off, the size of the order-5 error at dt = 0.25) is within 0.5 of the design order
    between the two finest pairs (at dt = 2 ARK4 and ext5 are still pre-asymptotic)."""
    order = imex.TABLEAUX[name].order
    runs = [final_modes("imex", dt=dt, adaptive=False, tableau=name)[0] for dt in (2.0, 1.0, 0.5, 0.25)]
    diffs = np.array([np.abs(a - b).max() for a, b in zip(runs, runs[1:])])
    observed = np.log2(diffs[-2] / diffs[-1])
    assert abs(observed - order) < 0.5, (diffs, observed)


@pytest.mark.parametrize("name", METHODS)
def test_adaptive_imex_meets_its_tolerance(name, rk_reference):
    """Adaptive steps at tolerance 1e-9 per step: the final amplitudes (O(1e-2)) agree with RK45
    within 20 x the tolerance (the global error sums ~10-80 local errors, each below the
    tolerance), and tightening the tolerance 100-fold takes more steps."""
    got, info = final_modes("imex", adaptive=True, tolerance=1e-9, tableau=name)
    assert np.abs(got - rk_reference).max() < 20 * 1e-9
    _, tight = final_modes("imex", adaptive=True, tolerance=1e-11, tableau=name)
    assert tight["steps"] > info["steps"]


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


def dilute_hot_state(grid):
    """Density 1 +- 0.75 along x at uniform pressure: the dilute cells are 7x hotter, so their
    kinematic viscosity sqrt(T) eta*/N is ~10x the homogeneous one."""
    x = grid.cell_coords[..., 0]
    n = 1 + 0.75 * np.sin(2 * np.pi * x / (grid.axes_bounds[0][1] - grid.axes_bounds[0][0]))
    return initial.from_primitives(grid, n - 1, 0 * n, 0 * n, 1 / n - 1)


@pytest.mark.parametrize("tableau, bounded", [("ars443", True), ("ext4", True), ("ars443", False)])
def test_bounded_implicit_operator_keeps_large_steps_stable(tableau, bounded, monkeypatch):
    """Strongly nonlinear state (dilute_hot_state, 48^2, L = 20, alpha = 0.8): with the bound on
    the implicit viscosity and diffusivity, ARS(4,4,3) and ext4 run s = 0 ... 6 in fixed steps dt = 0.5
    (dt nu0 k_max^2 ~ 100, 40x the explicit limit) and stays within 5 % of an adaptive reference
    in every field; with the homogeneous coefficients instead (r up to ~10, unstable beyond
    z ~ 0.3, see the test above) the same run blows up."""
    pde = ConfinedGasPDE(0.8, 0.02)
    grid = make_grid([20.0, 20.0], (48, 48))
    state = pde.project(dilute_hot_state(grid))
    ref = pde.solve(state, 6.0, tracker=None, solver="imex", adaptive=True, tolerance=1e-7)
    if not bounded:   # the homogeneous coefficients as the "range" of the state
        h = pde.homogeneous_rates(0.0)
        monkeypatch.setattr(transport.LocalTransport, "diffusivities",
                            lambda self, u, d_h: (h["eta"],) * 2 + (h["kappa"],) * 2 + (h["eta"],) * 2)
    try:
        out = pde.solve(state, 6.0, tracker=None, solver="imex", dt=0.5, adaptive=False, tableau=tableau)
        error = np.abs(out.data - ref.data).max()
    except Exception as err:   # UnphysicalStateError: NaN or negative T
        error = np.inf
        print(err)
    if bounded:
        assert error < 0.05, error
    else:
        assert error > 0.05, error


@pytest.mark.parametrize("scheme", ["fd", "spectral"])
def test_implicit_operator_is_the_linearised_rhs(scheme):
    """The implicit block L0 (the scheme's symbols, incl. the FD Rhie–Chow term) applied to a
    random perturbation with content up to the grid scale equals the central difference
    [F(u_H + e v) - F(u_H - e v)]/(2 e) of the compiled RHS: error O(e^2) ~ 1e-8 plus round-off
    1e-16/e = 1e-12 of the scale (measured 3.7e-9 fd, 1.4e-9 spectral); accepted 1e-7.  With the
    FD pc term dropped the mismatch is 0.48.  And (I - h L0) applied to the implicit solve of r
    gives r back (the closed-form 3x3 inverse, to round-off)."""
    pde = ConfinedGasPDE(0.9, 1e-3, scheme=scheme)
    grid = make_grid([20.0, 15.0], (16, 12))
    disc = pde.discretisation(grid)
    v = pde.project(initial.random_fields(grid, 0.3, 10.0, seed=7)).data - imex.U_H[:, None, None]
    rhs = pde.make_rhs(grid)
    e = 1e-4
    u_h = np.broadcast_to(imex.U_H[:, None, None], v.shape)
    want = disc.fft((rhs(u_h + e * v, 0.0) - rhs(u_h - e * v, 0.0)) / (2 * e))
    symbols, rates = imex.operator_symbols(disc), imex.operator_rates(pde, 0.0)
    got, x = np.empty_like(want), np.empty_like(want)
    imex.implicit_operator(*symbols, rates, 0.0, disc.fft(v), got)
    assert np.abs(got - want).max() < 1e-7 * np.abs(want).max()
    imex.implicit_operator(*symbols, rates, 0.3, want, x)
    imex.implicit_operator(*symbols, rates, 0.0, x, got)
    assert np.abs(x - 0.3 * got - want).max() < 1e-12 * np.abs(want).max()


@pytest.mark.parametrize("scheme", ["fd", "spectral"])
def test_implicit_operator_in_the_moving_frame_is_the_linearised_rhs(scheme):
    """L0 about the frame moving at U (the Galilean map of :func:`~confgas.pde.imex.implicit_operator`)
    equals the central-difference linearisation of the compiled RHS about the uniform state moving
    at U, as in the test above (measured 2.8e-9 spectral, 5.2e-9 fd; L0 about rest misses by 0.37,
    0.40).  Elastic and Delta*_H = 1e-8, where zeta*_H vanishes: the rescaling terms zeta*_H M/2,
    zeta*_H E are not Galilean-covariant and stay explicit (a 2 % mismatch at alpha = 0.9)."""
    pde = ConfinedGasPDE(1.0, 1e-8, scheme=scheme)
    grid = make_grid([20.0, 15.0], (16, 12))
    disc = pde.discretisation(grid)
    frame = (0.3, -0.2)
    base = initial.from_primitives(grid, 0.0, *frame, 0.0).data
    v = pde.project(initial.random_fields(grid, 0.3, 10.0, seed=7)).data - imex.U_H[:, None, None]
    rhs = pde.make_rhs(grid)
    e = 1e-4
    want = disc.fft((rhs(base + e * v, 0.0) - rhs(base - e * v, 0.0)) / (2 * e))
    got = np.empty_like(want)
    imex.implicit_operator(*imex.operator_symbols(disc), imex.operator_rates(pde, 0.0, frame=frame), 0.0,
                           disc.fft(v), got)
    assert np.abs(got - want).max() < 1e-7 * np.abs(want).max()


def test_solver_leaves_py_pde_registry_alone_and_refuses_other_pdes():
    """Importing confgas.pde registers nothing with py-pde (a fresh interpreter); the solver class,
    made on first use, refuses a PDE that is not a ConfinedGasPDE with a clear message."""
    code = ("import pde.solvers.base as b; before = set(b.SolverBase._subclasses); import confgas.pde; "
            "print(sorted(set(b.SolverBase._subclasses) - before))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
    import pde
    state = pde.ScalarField.random_uniform(pde.UnitGrid([8]))
    with pytest.raises(ValueError, match="ConfinedGasPDE"):
        pde.DiffusionPDE().solve(state, 0.01, solver=imex.solver_class())


def grid_scale_growth(tableau, w, dt, k=12.6, steps=10):
    """Growth over ``steps`` fixed steps of a 1e-9 mode at wavenumber k (the top of a 128^2 grid
    of side 20) on a uniform state moving at speed w along k (8^2 grid of side 2 pi/k); inf if the
    run goes unphysical."""
    pde = ConfinedGasPDE(0.8, 0.02)
    grid = make_grid([2 * np.pi / k] * 2, (8, 8))
    homogeneous = initial.with_modes(grid, [])
    state = homogeneous.copy()
    state.data[...] = (initial.from_primitives(grid, 0.0, w, 0.0, 0.0).data
                       + initial.with_modes(grid, [dict(k=k, rho=1e-9, w_par=1e-9, theta=1e-9)]).data
                       - homogeneous.data)
    start = np.abs(mode_amplitudes(state.data, grid, [(k, 0)])).max()
    try:
        out = pde.solve(state, steps * dt, tracker=None, solver="imex", adaptive=False, dt=dt, tableau=tableau)
    except Exception:   # UnphysicalStateError: the perturbation blew up
        return np.inf
    return np.abs(mode_amplitudes(out.data, grid, [(k, 0)])).max() / start


@pytest.mark.parametrize("tableau", ["ars443", "ext4"])
def test_large_steps_on_a_uniform_flow(tableau):
    """A grid-scale mode (k = 12.6, every mode there is damped) stays bounded at dt = 3.2 on a
    state at rest, sound and diffusion being implicit, and, L0 being linearised about the moving
    frame, at dt = 0.8 on the same state moving at w = 0.5 (dt w k = 5), where L0 about rest was
    stable only to dt = 0.4 (0.2 without the density diffusion; bench_pde_scale.md).  Bounded means
    no growth over ten steps (measured 0.78 ars443, 0.87 ext4; about rest: 4e3, 3e5)."""
    assert grid_scale_growth(tableau, 0.0, 3.2) < 1.0
    assert grid_scale_growth(tableau, 0.5, 0.8) < 1.0


@pytest.mark.parametrize("tableau", ["ars443", "ext4", "ext5"])
@pytest.mark.parametrize("density_diffusion", [False, True])
def test_density_diffusion_in_L0_lifts_the_advective_limit(tableau, density_diffusion, monkeypatch):
    """The module docstring's stabilisation: a zero-mean flow (density and shear modes of 0.2 in a
    box of 10 l, 128^2, top of the band k = 27) at dt = 0.6 (dt |w| k_max ~ 3, beyond the explicit
    advective limit of ~1.5) blows up in 20 steps with the exact linearisation as L0, and stays
    bounded once L0 diffuses the density at k > K_RHO (modes 4 ... n/3 of the box then hold ~2e-8,
    the harmonics the flow makes by s = 12; the 1e-6 threshold separates that from a blow-up)."""
    monkeypatch.setitem(imex.TABLEAUX, tableau,
                        dataclasses.replace(imex.TABLEAUX[tableau], density_diffusion=density_diffusion))
    pde = ConfinedGasPDE(0.8, 0.02)
    box, n, dt = 10.0, 128, 0.6
    grid, k = make_grid([box, box], (n, n)), 2 * np.pi / box
    state = pde.project(initial.with_modes(grid, [dict(k=(k, 0), rho=0.2), dict(k=(0, k), w_perp=0.2)]))
    top = [(m * k, 0) for m in range(4, n // 3)]
    try:
        out = pde.solve(state, 20 * dt, tracker=None, solver="imex", adaptive=False, dt=dt, tableau=tableau)
        top_size = np.abs(mode_amplitudes(out.data, grid, top)).max()
    except Exception:   # UnphysicalStateError: the top modes blew up
        top_size = np.inf
    assert (top_size < 1e-6) == density_diffusion
