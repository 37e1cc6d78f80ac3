"""The nonlinear PDE at finite density (docs/enskog.md#nonlinear-equations): the compiled Enskog right-hand side
against the plain-numpy one, the homogeneous state on the Enskog clock, small-amplitude modes against the
Enskog linear theory, conservation, and the refusals."""

import h5py
import numpy as np
import pytest
from pde_helpers import CASES, SMOOTH_MODES, linear_reference, relative_error, run_mode, temperature

from confgas.errors import UnphysicalStateError
from confgas.pde import ConfinedGasPDE, initial, make_grid, weno
from confgas.pde import equations as eq
from confgas.pde.noise import Noise
from confgas.pde.run import run
from confgas.pde.spectral import symbols
from confgas.theory import TransportTable, enskog, homogeneous


@pytest.fixture(scope="module")
def dense_tables():
    """Enskog tables by (alpha, density); one basis table per alpha serves every density (cached)."""
    cache = {}

    def get(alpha, density):
        if (alpha, density) not in cache:
            cache[alpha, density] = TransportTable(alpha, density=density)
        return cache[alpha, density]

    return get


@pytest.mark.parametrize("alpha, d_h, amplitude, density",
                         [(0.9, 1e-3, 0.05, 0.05), (0.9, 0.0781695, 0.3, 0.2), (0.5, 0.7, 0.2, 0.3)])
def test_spectral_enskog_rhs_equals_numpy_reference(dense_tables, alpha, d_h, amplitude, density):
    """The compiled kernel (cubics of the 17 Delta*-pieces, per-cell chi(phi_H N)) against
    :func:`confgas.pde.equations.rhs_reference` (table lookups and :func:`confgas.theory.enskog.coefficients`
    at every cell's own density): the same equations and derivatives, so they agree to round-off plus the
    resampling error (RTOL = 2e-9 of each piece's scale), 1e-9 of the RHS scale as in the dilute test.  The
    cases span the cooling branch, a T range across Delta*_st and the heating branch, n = 0.05 ... 0.3."""
    pde = ConfinedGasPDE(alpha, d_h, scheme="spectral", table=dense_tables(alpha, density))
    grid = make_grid([40.0, 30.0], (24, 20))
    spec = pde.discretisation(grid)
    gx, gy, _ = symbols(grid)

    def grad(f):
        f_hat = spec.fft(f)
        return spec.ifft(gx * f_hat), spec.ifft(gy * f_hat)

    u = spec.project(initial.random_fields(grid, amplitude, 0.6, seed=3).data)
    got = pde.make_rhs(grid)(u, 0.0)
    ref = spec.ifft(spec.mask * spec.fft(eq.rhs_reference(u, grad, d_h, pde.table, chain_rule=True)))
    assert np.abs(got - ref).max() < 1e-9 * np.abs(ref).max()
    # the same state with the dilute model differs at O(phi chi): the test sees the Enskog terms
    dilute = ConfinedGasPDE(alpha, d_h, scheme="spectral").make_rhs(grid)(u, 0.0)
    assert np.abs(dilute - got).max() > 1e-2 * np.abs(ref).max()


def test_enskog_homogeneous_run_is_on_the_enskog_clock(tmp_path, dense_tables):
    """The homogeneous state is an exact fixed point at any density (to round-off), and the reference
    Delta*_H(s) is the theory's Enskog homogeneous state (dilute ODE on the clock chi s, docs/enskog.md): RK4 on
    the table against DOP853 of the normal-solution ODEs, 1e-8 relative as in the dilute test; the dilute
    trajectory is 10 % away by s = 20 at n = 0.3 (chi = 1.54)."""
    table = dense_tables(0.75, 0.3)
    s = np.linspace(0, 20, 21)
    pde = ConfinedGasPDE(0.75, 1e-3, table=table)
    grid = make_grid([10.0, 10.0], (8, 8))
    path, final, _ = run(pde, initial.from_primitives(grid, 0, 0, 0, 0), s[-1], tmp_path / "h.h5",
                         progress=False, sample_interval=1.0)
    with h5py.File(path) as h5:
        t, ref = h5["pde/reference/time"][()], h5["pde/reference/value"][()]
    theory = homogeneous(alpha=0.75, delta_star0=1e-3, s=t, table=table)
    dilute = homogeneous(alpha=0.75, delta_star0=1e-3, s=t)
    assert np.abs(ref[:, 0] / theory.delta_star - 1).max() < 1e-8
    assert np.abs(ref[:, 0] / dilute.delta_star - 1).max() > 0.1
    assert np.abs(final.data - np.array([1, 0, 0, 0.5])[:, None, None]).max() < 1e-14


@pytest.mark.parametrize("case", ["fig3", "fig4"])
@pytest.mark.parametrize("solver", ["runge-kutta", "imex"])
def test_enskog_modes_follow_the_enskog_linear_theory(dense_tables, case, solver):
    """Small-amplitude single modes at n = 0.3 (phi = 0.24) against the Enskog linear equations
    (docs/enskog.md#linear-equations: C_n, C_T, gamma, (1 + beta), chi zeta, chi psi), integrated
    independently by :func:`confgas.theory.linear_modes`.  Tolerance 1e-5 of each field's maximum as for the
    dilute test (nonlinear O(A^2) correction, measured <= 3.3e-6); the dilute linear theory misses by
    3-120 %, so every Enskog term of the linear operator is tested."""
    alpha, d0, k, amps = CASES[case]
    amps = {f: 0.1 * a for f, a in amps.items()}
    table = dense_tables(alpha, 0.3)
    s = np.linspace(0, 100, 26)
    got = run_mode(alpha, d0, k, amps, s, solver=solver, tolerance=1e-11, table=table)
    err = relative_error(got, linear_reference(alpha, d0, k, amps, s, table=table))
    assert np.all(err < 1e-5), err
    assert relative_error(got, linear_reference(alpha, d0, k, amps, s)).max() > 0.3


def test_enskog_rhs_conserves_mass_and_momentum(dense_tables):
    """As the dilute kernels: sum dN/ds = 0 and sum dM/ds = (zeta*_H/2) sum M to 1e-13 of the flux scale (the
    Enskog pressure and bulk stress are flux divergences too); zeta*_H is chi(phi_H) times the dilute rate."""
    table = dense_tables(0.8, 0.2)
    pde = ConfinedGasPDE(0.8, 0.05, table=table)
    grid = make_grid([20.0, 20.0], (16, 16))
    u = pde.project(initial.random_fields(grid, 0.2, 1.5, seed=5)).data
    rate = pde.make_rhs(grid)(u, 0.0)
    zeta_h = pde.homogeneous_rates(0.0)["zeta"]
    assert zeta_h == pytest.approx(table.factors.chi * float(TransportTable(0.8)(pde.delta_h(0.0)).zeta), rel=1e-12)
    scale = np.abs(rate).max() * u[0].size
    assert abs(rate[0].sum()) < 1e-13 * scale
    for a in (1, 2):
        assert abs(rate[a].sum() - zeta_h / 2 * u[a].sum()) < 1e-13 * scale


def test_too_dense_cluster_stops_with_its_packing_fraction(dense_tables):
    """A cell beyond PHI_MAX = 0.5 (n = 0.3: phi_H = 0.236, so N > 2.12) is outside the Enskog gas: the check
    names the cause, the packing fraction and the cell; the right-hand side reports it too."""
    table = dense_tables(0.8, 0.3)
    pde = ConfinedGasPDE(0.8, 0.05, table=table)
    grid = make_grid([20.0, 20.0], (16, 16))
    rho = np.zeros(grid.shape)
    rho[3, 5] = 1.5                     # N = 2.5: phi = 0.589
    u = initial.from_primitives(grid, rho, 0, 0, 0).data
    with pytest.raises(UnphysicalStateError, match=r"packing fraction.*phi = 0\.589.*cell \(3, 5\)"):
        pde.check(u, 0.0, grid)
    prim, coef = np.empty((4, *grid.shape)), np.empty((eq.N_COEF, *grid.shape))
    eq.primitives(u, prim)
    assert pde.transport.fill(prim, 0.05, coef) == (eq.TOO_DENSE, 3 * 16 + 5)
    assert enskog.PHI_MAX == 0.5


def test_the_torquato_closure_takes_a_cluster_to_random_close_packing():
    """With contact = "torquato" (chi diverging at phi_c = 0.82) the cell of phi = 0.589 that stops Henderson's gas
    is admitted, with Torquato's chi in its coefficients; a cell beyond that closure's phi_max = 0.81 stops the run
    naming the closure."""
    table = TransportTable(0.8, density=0.3, contact="torquato")
    pde = ConfinedGasPDE(0.8, 0.05, table=table)
    grid = make_grid([20.0, 20.0], (16, 16))
    rho = np.zeros(grid.shape)
    rho[3, 5] = 1.5                     # N = 2.5: phi = 0.589
    u = initial.from_primitives(grid, rho, 0, 0, 0).data
    pde.check(u, 0.0, grid)
    status, _, (phi, chi, _) = pde.transport.density_fields(u[0])
    assert status == eq.OK and chi[3, 5] == enskog.CONTACT_VALUES["torquato"].chi(phi[3, 5])
    rho[3, 5] = 0.81 / table.factors.phi - 1 + 0.05   # phi = 0.81 + 0.05 phi_H
    u = initial.from_primitives(grid, rho, 0, 0, 0).data
    with pytest.raises(UnphysicalStateError, match=r"phi = 0\.82.*closure 'torquato'.*cell \(3, 5\)"):
        pde.check(u, 0.0, grid)


@pytest.mark.parametrize("scheme", ["fd", "fv"])
def test_dilute_only_schemes_and_noise_refuse_a_dense_table(dense_tables, scheme):
    """The schemes without the Enskog pressure and bulk viscosity, and the dilute noise, refuse a dense table
    with the reason and the alternative (no silent dilute run)."""
    table = dense_tables(0.8, 0.1)
    with pytest.raises(ValueError, match=rf'scheme "{scheme}" is dilute only.*spectral'):
        ConfinedGasPDE(0.8, 0.05, scheme=scheme, table=table)
    with pytest.raises(ValueError, match="fluctuations need density = 0"):
        ConfinedGasPDE(0.8, 0.05, table=table, fluctuations=Noise(density=0.1))


def smooth_rhs_error(table, n):
    """|weno - spectral| of the RHS of the smooth nonlinear state of test_pde_convergence on n^2."""
    grid = make_grid([40.0, 40.0], (n, n))
    u = initial.with_modes(grid, SMOOTH_MODES).data
    rates = [ConfinedGasPDE(0.9, 1e-3, scheme=s, table=table).make_rhs(grid)(u, 0.0) for s in ("weno", "spectral")]
    return np.abs(rates[0] - rates[1]).max()


def test_weno_enskog_rhs_converges_at_fourth_order(dense_tables):
    """The weno scheme with the Enskog pressure (p* reconstructed by WENO-Z with the primitive fields), bulk
    stress and signal speeds against the spectral RHS at n = 0.3, as the dilute test: measured errors 1.5e-4,
    5.5e-6, 2.1e-7 (16, 32, 64; orders 4.8, 4.7).  Accepted: orders > 3.5 (a face p* taken from the cell
    instead, first order, gives ~1)."""
    errors = [smooth_rhs_error(dense_tables(0.9, 0.3), n) for n in (16, 32, 64)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 3.5), (errors, orders)


def test_weno_enskog_mode_follows_the_enskog_linear_theory(dense_tables):
    """Fig. 4 mode (0.1 x the seed's amplitudes) at n = 0.3 on 16^2 and 32^2 with SSP-RK3, against the Enskog
    linear theory: measured max errors 4.6e-4, 2.5e-5 (order 4.2), as the dilute weno test.  Accepted: order > 3
    and the 32^2 error below 1e-4."""
    alpha, d0, k, amps = CASES["fig4"]
    amps = {f: 0.1 * a for f, a in amps.items()}
    table = dense_tables(alpha, 0.3)
    s = np.linspace(0, 100, 26)
    ref = linear_reference(alpha, d0, k, amps, s, table=table)
    errors = np.array([relative_error(run_mode(alpha, d0, k, amps, s, scheme="weno", n=n, solver="ssp-rk3",
                                               table=table), ref).max() for n in (16, 32)])
    assert np.log2(errors[0] / errors[1]) > 3 and errors[1] < 1e-4, errors


def test_hllc_with_the_enskog_pressure_keeps_a_stationary_contact():
    """Equal states: the Euler flux with p = N T~ p*/2 and the energy flux (E + p) w_a (E's internal part N T~/2
    at any density).  A contact at rest between a dense cold and a dilute hot side with the same pressure
    (N T~ p* equal, p* different): HLLC resolves it exactly, zero mass and energy flux and momentum flux p."""
    n, wx, wy, t, ps, g = 1.3, 0.4, -0.2, 0.7, 1.6, 2.1
    p, e = n * t * ps / 2, n * t / 2 + n * (wx ** 2 + wy ** 2) / 2
    for a, w in ((0, wx), (1, wy)):
        got = weno.hllc(a, n, wx, wy, t, ps, g, n, wx, wy, t, ps, g)
        expected = [n * w, n * w * wx + p * (a == 0), n * w * wy + p * (a == 1), (e + p) * w]
        assert np.allclose(got, expected, rtol=1e-14, atol=1e-15)
    # left: N = 2, T~ = 0.5, p* = 2 (p = 1); right: N = 1, T~ = 1.6, p* = 1.25 (p = 1)
    got = weno.hllc(0, 2.0, 0.0, 0.0, 0.5, 2.0, 3.0, 1.0, 0.0, 0.0, 1.6, 1.25, 1.8)
    assert np.allclose(got, [0.0, 1.0, 0.0, 0.0], atol=1e-14)


def test_rusanov_speed_with_the_enskog_sound_keeps_the_parts_admissible(dense_tables):
    """The lemma of the positivity limiter at finite density: u -+ F_a(u)/s has N > 0 and internal energy > 0
    for s = |w_a| + sqrt(T~ sound) with the cells' own p* and sound factor (transport.py), on 2000 random cells
    at n = 0.3 with local phi up to 0.47 (p* up to 2.3) and fast, cold flow; with s = |w_a| + sqrt(T~) (the
    dilute speed) some fail, so the check can fail."""
    table = dense_tables(0.7, 0.3)
    pde = ConfinedGasPDE(0.7, 0.05, table=table)
    rng = np.random.default_rng(4)
    shape = (40, 50)
    prim = np.array([rng.uniform(0.05, 2.0, shape), rng.normal(0, 5, shape), rng.normal(0, 5, shape),
                     10 ** rng.uniform(-1, 1, shape)])
    coef = np.empty((eq.N_COEF, *shape))
    assert pde.transport.fill(prim, 0.05, coef)[0] == eq.OK
    assert coef[5].max() > 2.0
    dilute_failures = 0
    for (n, wx, wy, t), ps, g in zip(prim.reshape(4, -1).T, coef[5].ravel(), coef[7].ravel()):
        u = np.array([n, n * wx, n * wy, 0.5 * n * (t + wx * wx + wy * wy)])
        for a, w in ((0, wx), (1, wy)):
            f = np.array(eq.flux(a, n, wx, wy, t, ps, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
            for speed, count in ((abs(w) + np.sqrt(t * g), False), (abs(w) + np.sqrt(t), True)):
                ok = all(v[0] > 0 and v[3] - 0.5 * (v[1] ** 2 + v[2] ** 2) / v[0] > 0
                         for v in (u - f / speed, u + f / speed))
                assert ok or count
                dilute_failures += count and not ok
    assert dilute_failures > 0


def test_weno_ssp_run_at_finite_density_conserves_and_stays_positive(dense_tables):
    """A nonlinear weno/SSP-RK3 run at n = 0.2 (random fields, rms 0.2, to s = 3): sum N conserved to
    round-off (1e-12), N and T~ > 0 throughout (the limiter), and the run differs from the dilute one."""
    table = dense_tables(0.8, 0.2)
    grid = make_grid([20.0, 20.0], (32, 32))
    state = initial.random_fields(grid, 0.2, 1.0, seed=2)
    out = ConfinedGasPDE(0.8, 0.05, scheme="weno", table=table).solve(state, 3.0, tracker=None, solver="ssp-rk3")
    dilute = ConfinedGasPDE(0.8, 0.05, scheme="weno").solve(state, 3.0, tracker=None, solver="ssp-rk3")
    assert abs(out.data[0].sum() / state.data[0].sum() - 1) < 1e-12
    assert out.data[0].min() > 0 and temperature(out.data).min() > 0
    assert np.abs(out.data - dilute.data).max() > 1e-3
