"""Fluctuating hydrodynamics in the finite-volume scheme (confgas.pde.weno_noise with the split SSP
solver): the face noise of one step against its discrete covariance, the limiter, the equilibrium
structure factors, reproducibility and the errors."""

import math

import h5py
import numpy as np
import pytest
from pde.trackers import CallbackTracker

from confgas.pde import ConfinedGasPDE, initial, make_grid, weno_noise
from confgas.pde import noise as nz
from confgas.pde.run import run, run_scene

SOLVER = "ssp-rk3-rkl2"
S_EXACT = np.array([1.0, 0.5, 0.5, 1.0])     # equilibrium S of rho, w_x, w_y, theta per particle (ideal gas)


def at_rest(box, shape, density, seed=1, **amplitudes):
    grid = make_grid(box, shape)
    pde = ConfinedGasPDE(1.0, 1e-12, scheme="weno", fluctuations=nz.Noise(density, seed=seed, **amplitudes))
    pde.reference.extend(1e4)
    return pde, grid, initial.from_primitives(grid, *np.zeros((4, *shape)))


def face_symbol(k, h):
    """|D C|^2 of the noise of one axis: the face difference (2/h) sin(kh/2) times the face correction
    (26 - 2 cos kh)/24 = 1 + sin^2(kh/2)/6 (derived by hand from the stencils, not from the code)."""
    s2 = np.sin(k * h / 2) ** 2
    return 4 * s2 / h ** 2 * (1 + s2 / 6) ** 2


def internal_energy(u):
    return u[3] - 0.5 * (u[1] ** 2 + u[2] ** 2) / u[0]


def test_one_step_face_noise_has_the_discrete_covariance():
    # at rest, T~ = 1: the momentum increment of mode k has <|dM_a,k|^2> = N_cells var visc (S_x + S_y)
    # per component (W_aa and W_ba through the x and y faces, independent), the energy increment the same
    # with cond, mass none.  600 draws of ~90 independent modes: the band mean of the ratio has relative
    # standard error sqrt(1/(draws n_modes)) ~ 0.4 % per component; 4.5 sigma.  The symbol without the face
    # correction (1 + sin^2/6)^2 would be off by 5-25 % a mode
    (lx, ly), (nx, ny), density, dt, draws = (2.0, 3.0), (8, 12), 1e-3, 0.002, 600
    pde, grid, state = at_rest([lx, ly], (nx, ny), density)
    disc, u = pde.discretisation(grid), state.data
    dx, dy = grid.discretization
    rng, out = np.random.default_rng(11), np.empty_like(u)
    acc = np.zeros((4, nx, ny // 2 + 1))
    cross = np.zeros((nx, ny // 2 + 1))
    for _ in range(draws):
        status, _, limited = disc.stochastic_step(u, pde.delta_h(0.0), rng.standard_normal((7, nx, ny)),
                                                  pde.fluctuations, dt, out)
        assert status == 0 and limited == 0
        f = np.fft.rfft2(out - u)
        acc += np.abs(f) ** 2
        cross += (f[1] * np.conj(f[2])).real
    acc, cross = acc / draws, cross / draws
    kx = 2 * np.pi * np.fft.fftfreq(nx, dx)[:, None]
    ky = 2 * np.pi * np.fft.rfftfreq(ny, dy)[None, :]
    symbol = face_symbol(kx, dx) + face_symbol(ky, dy)
    band = symbol > 0
    rates = pde.homogeneous_rates(0.0)
    scale = nx * ny * density / (dx * dy) * dt
    # independent modes: the k_y = 0 and Nyquist columns of the rfft layout hold each mode twice (k and -k)
    n_modes = band[:, 1:-1].sum() + (band[:, 0].sum() + band[:, -1].sum()) / 2
    sigma = math.sqrt(1 / (draws * n_modes))
    for row, coefficient in ((1, rates["eta"]), (2, rates["eta"]), (3, rates["kappa"] / 2)):
        ratio = acc[row][band] / (scale * coefficient * symbol[band])
        assert abs(ratio.mean() - 1) < 4.5 * sigma, (row, ratio.mean(), sigma)
    # the two momentum components are uncorrelated (as the continuum's k_b k_d <S_ab S_cd> for a != c)
    assert abs(cross[band].sum()) < 4.5 * np.sqrt(acc[1][band] * acc[2][band]).sum() / math.sqrt(draws * n_modes)
    np.testing.assert_array_equal(acc[0], 0.0)


def test_the_limiter_keeps_each_cell_above_the_floor_and_conserves_momentum_and_energy():
    # a step of noise far beyond a cell's internal energy (100 particles a cell, dt = 30): many faces are
    # limited, yet no cell falls below NOISE_FLOOR of its internal energy, N is untouched and the face
    # increments cancel in the totals (rounding ~1e-16 per cell)
    pde, grid, state = at_rest([2.0, 2.0], (8, 8), 6.25e-4)
    disc, u = pde.discretisation(grid), state.data.copy()
    rng, out = np.random.default_rng(3), np.empty_like(u)
    u[1] += 0.3 * rng.standard_normal(u[0].shape)           # a state with flow, so that the kinetic part counts
    u[3] += 0.5 * (u[1] ** 2) / u[0]
    status, _, limited = disc.stochastic_step(u, pde.delta_h(0.0), rng.standard_normal((7, 8, 8)), pde.fluctuations,
                                              30.0, out)
    assert status == 0 and limited > 10
    assert np.all(internal_energy(out) >= weno_noise.NOISE_FLOOR * internal_energy(u) * (1 - 1e-12))
    np.testing.assert_array_equal(out[0], u[0])
    np.testing.assert_allclose(out[1:].sum(axis=(1, 2)), u[1:].sum(axis=(1, 2)), rtol=0, atol=1e-12 * 64)


def test_smooth_noise_is_limited_only_where_a_cell_would_fall_below_the_floor():
    # band-limited noise (|k| <= 1.3 on a 10 l box, 12 lattice vectors) over a long step from a state with
    # flow and temperature modes: its smooth face fluxes are ~1/(k h) = 2.5 x their differences, so a
    # per-face rule would limit faces although every cell keeps > 80 % of its internal energy
    grid = make_grid([10.0, 10.0], (16, 16))
    state = initial.with_modes(grid, [dict(k=0.6283185307179586, rho=0.3, w_perp=0.3),
                                      dict(k=[0.0, 0.6283185307179586], theta=0.2)])
    pde = ConfinedGasPDE(0.7, 1e-3, scheme="weno", fluctuations=nz.Noise(0.05, k_max=1.3))
    pde.reference.extend(10.0)
    disc, u = pde.discretisation(grid), state.data
    out = np.empty_like(u)
    z = np.random.default_rng(0).standard_normal((7, 16, 16))
    status, _, limited = disc.stochastic_step(u, pde.delta_h(0.0), z, pde.fluctuations, 0.3, out)
    assert status == 0 and limited == 0
    assert 0.5 < (internal_energy(out) / internal_energy(u)).min() < 0.99     # the noise did act


def structure_factors(pde, state, t_end, t_skip, interval):
    """Time-averaged S = N_p <|f_k|^2> of (rho, w_x, w_y, theta) from a run, and the number of samples."""
    acc, count = [0.0], [0]

    def sample(st, t):
        if t >= t_skip:
            u = st.data
            wx, wy = u[1] / u[0], u[2] / u[0]
            f = np.array([u[0] - 1, wx, wy, 2 * u[3] / u[0] - wx ** 2 - wy ** 2 - 1])
            acc[0] = acc[0] + np.abs(np.fft.rfft2(f) / u[0].size) ** 2
            count[0] += 1

    pde.solve(state, t_end, dt=0.05, solver=SOLVER, tracker=[CallbackTracker(sample, interval)])
    lx, ly = (b[1] - b[0] for b in state.grid.axes_bounds)
    return acc[0] / count[0] * (lx * ly / pde.fluctuations.density), count[0]


def wavenumbers(grid):
    dx, dy = grid.discretization
    nx, ny = grid.shape
    return np.hypot(2 * np.pi * np.fft.fftfreq(nx, dx)[:, None], 2 * np.pi * np.fft.rfftfreq(ny, dy)[None, :])


def test_equilibrium_structure_factors_of_the_long_waves():
    # alpha = 1 on a 2 l box, 8^2 cells of 1560 particles: the modes with k h <= 1.12 (|k| = pi, pi sqrt 2;
    # 4 independent modes) must have the equilibrium S of every field.  Samples every 0.5 s are nearly
    # independent (the slowest mode decorrelates at 2 eta* k^2 = 3.9/s: effective size M/1.31), so the band
    # mean has relative error sqrt(1.31/(4 M)) ~ 3 % (M = 391); 4.5 sigma.  WENO-Z's weights without the
    # smoothness floor give 0.74 for the density (the upwind dissipation of the noise, weno_noise docstring)
    pde, grid, state = at_rest([2.0, 2.0], (8, 8), 1e-5, seed=4)
    s, m = structure_factors(pde, state, 200.0, 5.0, 0.5)
    k = wavenumbers(grid)
    band = (k > 0) & (k * grid.discretization[0] <= 1.12)
    ratio = s[:, band].mean(axis=1) / S_EXACT
    np.testing.assert_allclose(ratio, 1.0, atol=4.5 * math.sqrt(1.31 / (4 * m)))


@pytest.mark.slow
def test_equilibrium_structure_factors_at_every_resolved_k():
    # 16^2 cells of the same gas, s = 400 (789 samples): the velocities and the temperature at every
    # resolved k within 12 % of the equilibrium (the step's damping of the grid scale, lambda dt <= 1,
    # lowers it by up to 8 %; docs/fluctuations.md#finite-volume-noise) and the long waves (k h <= 0.56,
    # 4 modes) of every field within 4.5 standard errors (3 % per band here)
    pde, grid, state = at_rest([2.0, 2.0], (16, 16), 1e-5, seed=5)
    s, m = structure_factors(pde, state, 400.0, 5.0, 0.5)
    k = wavenumbers(grid)
    resolved = k > 0
    ratio = s[1:, resolved] / S_EXACT[1:, None]
    sigma_mode = math.sqrt(1.31 / m)
    assert np.all(np.abs(ratio - 1) < 0.08 + 4.5 * sigma_mode), np.abs(ratio - 1).max()
    long = resolved & (k * grid.discretization[0] <= 0.56)
    np.testing.assert_allclose(s[:, long].mean(axis=1) / S_EXACT, 1.0, atol=4.5 * math.sqrt(1.31 / (4 * m)))


@pytest.mark.slow
def test_transverse_correlation_decays_with_the_discrete_shear_rate():
    # C(t)/C(0) of the transverse velocity at k_min = pi (box 2 l, 8^2) against exp(-eta* S(k) t), S the
    # scheme's dissipation symbol (0.994 k^2 here); errors from 10 batch means of a run to s = 1000
    pde, grid, state = at_rest([2.0, 2.0], (8, 8), 1e-5, seed=7)
    series = []

    def sample(st, t):
        u = st.data
        f = np.fft.rfft2(u[1:3] / u[0]) / u[0].size
        series.append([f[1, 1, 0], f[0, 0, 1]])             # w_y at k = (pi, 0), w_x at (0, pi)

    pde.solve(state, 1000.0, dt=0.05, solver=SOLVER, tracker=[CallbackTracker(sample, 0.1)])
    series = np.array(series[50:])
    lags = np.array([2, 5, 10])                              # t = 0.2, 0.5, 1.0

    def corr(z):
        c0 = np.mean(np.abs(z) ** 2)
        return np.array([np.mean((z[lag:] * np.conj(z[:-lag])).real) for lag in lags]) / c0

    per_batch = np.array([[corr(b[:, j]) for j in range(2)] for b in np.array_split(series, 10)]).mean(axis=1)
    estimate, error = per_batch.mean(axis=0), per_batch.std(axis=0, ddof=1) / math.sqrt(10)
    rate = pde.homogeneous_rates(0.0)["eta"] * face_symbol(math.pi, 0.25)
    want = np.exp(-rate * lags * 0.1)
    # + 2e-3: the split step's own error in the decay, (lambda dt)^2 ~ 6e-4 at lambda dt = 0.025 (dt ~ 0.0125)
    assert np.all(np.abs(estimate - want) < 4 * error + 2e-3), (estimate, want, error)


def final_state(tmp_path, name, fluctuations, t_end=1.0, dt=0.02):
    grid = make_grid([10.0, 10.0], (16, 16))
    state = initial.with_modes(grid, [dict(k=0.6283185307179586, rho=0.01, w_perp=0.02)])
    pde = ConfinedGasPDE(0.9, 1e-3, scheme="weno", fluctuations=fluctuations)
    _, final, _ = run(pde, state, t_end, tmp_path / f"{name}.h5", solver=SOLVER, adaptive=False, dt=dt,
                         progress=False)
    return final.data


def test_zero_amplitudes_and_no_noise_give_the_same_run_bit_for_bit(tmp_path):
    # factors 0: the noise is drawn and multiplied by zero (exact zeros, no face limited), the smoothness
    # floors scale with the largest factor (zero) and H takes the deterministic step
    finals = [final_state(tmp_path, "plain", None),
              final_state(tmp_path, "zero", nz.Noise(0.05, stress=0.0, heat=0.0, seed=4))]
    np.testing.assert_array_equal(finals[0], finals[1])


def test_same_seed_same_run_bit_for_bit_and_another_seed_differs(tmp_path):
    finals = [final_state(tmp_path, str(i), nz.Noise(0.005, seed=seed)) for i, seed in enumerate((7, 7, 8))]
    np.testing.assert_array_equal(finals[0], finals[1])
    assert np.abs(finals[0] - finals[2]).max() > 1e-4      # noise of order sqrt(n* dt/dV) ~ 0.01


def test_a_fixed_step_beyond_the_noise_limit_is_refused(tmp_path):
    # 16^2 on 10 l: h^2/max(nu, chi) ~ 0.39/0.4, the noise limit 0.08 of it ~ 0.08; dt = 0.5 is beyond it
    with pytest.raises(ValueError, match="dt = 0.5 exceeds the limit"):
        final_state(tmp_path, "big", nz.Noise(0.005), dt=0.5)


def one_step_spectra(pde, grid, u, dt, draws, seed):
    disc, rng, out = pde.discretisation(grid), np.random.default_rng(seed), np.empty_like(u)
    acc = 0.0
    for _ in range(draws):
        disc.stochastic_step(u, pde.delta_h(0.0), rng.standard_normal((7, *grid.shape)), pde.fluctuations, dt, out)
        acc = acc + np.abs(np.fft.rfft2(out - u)) ** 2
    return acc / draws


def test_band_limited_face_noise_reaches_only_the_modes_below_k_max():
    # k_max = 1.5 k_min on a 2 l box: noise in |m| <= 1 only, there with the covariance of the full noise
    # (400 draws of 4 modes x 3 fields: 4.5 sigma of sqrt(1/(400 x 12)))
    pde, grid, state = at_rest([2.0, 2.0], (8, 8), 1e-3, seed=6)
    band_pde, _, _ = at_rest([2.0, 2.0], (8, 8), 1e-3, seed=6, k_max=1.5 * math.pi)
    full, band = (one_step_spectra(p, grid, state.data, 0.002, 400, 9) for p in (pde, band_pde))
    k = wavenumbers(grid)
    inside, outside = (k > 0) & (k <= 1.5 * math.pi), k > 1.5 * math.pi
    assert inside.sum() >= 4 and outside.sum() >= 20
    # the projection leaves only rounding outside the band: |f|^2 ~ (1e-16)^2 of the full noise's, 1e-20 with margin
    assert band[1:, outside].max() < 1e-20 * full[1:, outside].max()
    ratio = band[1:, inside].sum() / full[1:, inside].sum()
    assert abs(ratio - 1) < 4.5 * math.sqrt(2 / (400 * 3 * inside.sum())), ratio


def test_band_limited_noise_lifts_the_step_limit_and_counts_the_band_particles():
    # the seed's box on 64^2 (0.49 particles a cell: refused with noise on every face) with k_max = 3 k_min:
    # M = 28 lattice vectors, 2000/28 = 71 particles per band cell (no warning), and the step limit of the
    # band's stiffest mode: its symbol over the grid's largest (~ (k_max h)^2 / 10.9 ~ 1/140)
    pde = ConfinedGasPDE(0.7, 1e-3, scheme="weno", fluctuations=nz.Noise(0.05, k_max=3 * 0.6283185307179586 + 1e-9))
    grid = make_grid([10.0, 10.0], (64, 64))
    band, stiffness = pde.discretisation(grid).noise_band(pde.fluctuations)
    assert pde.fluctuations.check_grid(grid, band) == pytest.approx(100.0 / (0.05 * 28))
    h, k_max = 10.0 / 64, 3 * 0.6283185307179586
    # rel 0.01: the band's symbol is k^2 (1 + O((k h)^2/12)), k h = 0.29 -> 0.7 %
    assert stiffness == pytest.approx(k_max ** 2 / (2 * 4 / h ** 2 * (7 / 6) ** 2), rel=0.01)


def test_the_noise_needs_the_split_solver():
    grid = make_grid([10.0, 10.0], (8, 8))
    state = initial.with_modes(grid, [dict(k=0.6283185307179586, rho=0.01)])
    pde = ConfinedGasPDE(0.9, 1e-3, scheme="weno", fluctuations=nz.Noise(0.05))
    with pytest.raises(ValueError, match='use solver "ssp-rk3-rkl2"'):
        pde.solve(state, 1.0, solver="ssp-rk3")
    with pytest.raises(ValueError, match=r"use one of \['spectral', 'weno'\]"):
        ConfinedGasPDE(0.9, 1e-3, scheme="fd", fluctuations=nz.Noise(0.05))


def test_scene_with_weno_and_noise_runs_the_split_solver_adaptively(tmp_path):
    scene = dict(alpha=1.0, delta_star0=1e-12,
                 pde=dict(t_end=1.0, box=[2.0, 2.0], grid=[8, 8], progress=False, sample_interval=0.5, scheme="weno",
                          noise=dict(density=1e-3, seed=3)))
    path = run_scene(scene, tmp_path)
    with h5py.File(path) as f:
        attrs = f["pde"].attrs
        assert attrs["solver"] == SOLVER and attrs["status"] == "complete" and attrs["adaptive"]
        assert attrs["noise_density"] == 1e-3 and attrs["noise_seed"] == 3
        assert np.abs(f["pde/modes/value"][-1]).max() > 0        # the noise moved the tracked mode from rest
