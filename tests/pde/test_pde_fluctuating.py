"""Fluctuating hydrodynamics (confgas.pde.noise, confgas.pde.fluctuating): the discrete
fluctuation-dissipation balance at equilibrium, the noise of one step, reproducibility."""

import math

import h5py
import numpy as np
import pytest

from confgas.pde import ConfinedGasPDE, initial, make_grid
from confgas.pde import noise as nz
from confgas.pde.fluctuating import Stepper
from confgas.pde.run import run, run_scene

ETA_ELASTIC = 1 / (2 * math.sqrt(2 * math.pi))   # eta* of elastic disks, first Sonine (docs/checkpoints.md)
# equilibrium of the dilute gas in the seed's fields, per particle: S = N_p <|f_k|^2>, f_k the mode
# average of the field, N_p = V/n* (ideal gas: density Poisson, Maxwellian velocities, c_v = 1)
S_EXACT = np.array([1.0, 0.5, 0.5, 1.0])          # rho, w_x, w_y, theta


def equilibrium(box, shape, density, seed=1, **amplitudes):
    grid = make_grid(box, shape)
    pde = ConfinedGasPDE(1.0, 1e-12, fluctuations=nz.Noise(density, seed=seed, **amplitudes))
    pde.reference.extend(1e4)
    u = initial.from_primitives(grid, *np.zeros((4, *shape))).data
    return pde, grid, u


def primitive_spectra(u):
    """Mode averages f_k = <f e^{-ik.x}> of (rho, w_x, w_y, theta) on the rfft2 layout."""
    n = u[0]
    wx, wy = u[1] / n, u[2] / n
    fields = np.array([n - 1, wx, wy, 2 * u[3] / n - wx ** 2 - wy ** 2 - 1])
    return np.fft.rfft2(fields) / n.size


def test_equilibrium_structure_factors_are_exact_at_every_resolved_k():
    # alpha = 1: every resolved mode of rho, w_x, w_y, theta must have the equilibrium variance.
    # box 2 l: the slowest mode (transverse, k = pi) decorrelates at 2 eta* k^2 = 3.9 per unit s,
    # so samples every 0.5 s are nearly independent (|f|^2 autocorrelation e^-1.97 = 0.14 at lag
    # one: effective sample size M/1.31); n* = 1e-5 (1560 particles a cell) keeps the nonlinear
    # corrections ~1e-3, far below the statistical error
    pde, grid, u = equilibrium([2.0, 2.0], (16, 16), 1e-5)
    stepper = Stepper(pde, grid)
    x, t, h = stepper.disc.deviation_spectrum(u), 0.0, 0.1
    acc, m = 0.0, 0
    for i in range(4050):
        x, u = stepper.step(x, u, t, h)
        t += h
        if i >= 50 and i % 5 == 0:
            acc = acc + np.abs(primitive_spectra(u)) ** 2
            m += 1
    s = acc / m * (4.0 / 1e-5)
    band = stepper.disc.mask > 0
    band[0, 0] = False                     # k = 0: totals, conserved
    ratio = s[:, band] / S_EXACT[:, None]
    sigma = math.sqrt(1.31 / m)            # relative standard error of a mean of M exponential variates
    # every mode within 4.5 sigma (~200 modes x 4 fields: P(any beyond) ~ 1e-3 if the noise is right)
    assert np.max(np.abs(ratio - 1)) < 4.5 * sigma, np.max(np.abs(ratio - 1)) / sigma
    # the mean over the band within 4.5 of its standard error (bias; the modes k and -k of the
    # k_y = 0 column are one mode twice: count the band's modes as independent once, conservatively half)
    n_ind = band.sum() / 2
    np.testing.assert_allclose(ratio.mean(axis=1), 1.0, atol=4.5 * sigma / math.sqrt(n_ind))


def test_transverse_correlation_decays_with_the_shear_viscosity():
    # C(t)/C(0) of the transverse velocity at k_min = pi (box 2 l) is exp(-eta* k^2 t) for the
    # linearised equations; the Crank-Nicolson factor per step differs from exp(-lambda h) by
    # (lambda h)^3/12 = 6e-4 relative at lambda h = 0.197 (well below the statistical error);
    # the error of the estimate is taken from 10 batch means
    pde, grid, u = equilibrium([2.0, 2.0], (8, 8), 1e-5, seed=2)
    stepper = Stepper(pde, grid)
    x, t, h = stepper.disc.deviation_spectrum(u), 0.0, 0.1
    series = []
    for i in range(20050):
        x, u = stepper.step(x, u, t, h)
        t += h
        if i >= 50:
            f = primitive_spectra(u)
            series.append([f[2, 1, 0], f[1, 0, 1]])       # w_y at k = (pi, 0), w_x at (0, pi)
    series = np.array(series)
    lags = np.array([2, 5, 10])                            # t = 0.2, 0.5, 1.0
    batches = np.array_split(series, 10)

    def corr(z):
        c0 = np.mean(np.abs(z) ** 2)
        return np.array([np.mean((z[lag:] * np.conj(z[:-lag])).real) for lag in lags]) / c0

    per_batch = np.array([[corr(b[:, j]) for j in range(2)] for b in batches]).mean(axis=1)
    estimate, error = per_batch.mean(axis=0), per_batch.std(axis=0, ddof=1) / math.sqrt(len(batches))
    want = np.exp(-ETA_ELASTIC * math.pi ** 2 * lags * h)
    assert np.all(np.abs(estimate - want) < 4 * error + 1e-3), (estimate, want, error)


def test_one_step_noise_has_the_stated_covariance():
    # one increment W at the uniform state: the momentum increment of mode k is -i k.S_k with
    # <|S_ab,k|^2> = n* visc h/(dV N_cells) (two independent components), so
    # <|W_M,k|^2> = k^2 n* visc h/V; energy: <|W_E,k|^2> = k^2 n* cond h/V (T~ = 1).  500 draws:
    # relative error of the mean sqrt(1/500) = 4.5 % per mode, tested on the band mean
    pde, grid, u = equilibrium([2.0, 3.0], (8, 12), 1e-3, seed=5)
    stepper = Stepper(pde, grid)
    h, draws = 0.3, 500
    acc = sum(np.abs(stepper.increment(u, 0.0, h)) ** 2 for _ in range(draws)) / draws
    (nx, ny), (lx, ly) = grid.shape, (2.0, 3.0)
    gx, gy, lap, _ = stepper.disc.symbols()
    k2 = -lap
    band = stepper.disc.mask > 0
    band[0, 0] = False
    rates = pde.homogeneous_rates(0.0)
    visc, cond = rates["eta"], rates["kappa"] / 2
    # the spectrum of rfft2 is n_cells x the mode average
    scale = (nx * ny) ** 2 / (lx * ly)
    got_m = (acc[1] + acc[2])[band] / (scale * 1e-3 * h * k2[band])
    got_e = acc[3][band] / (scale * 1e-3 * h * k2[band])
    n_modes = band.sum() / 2
    assert abs(got_m.mean() / (2 * visc) - 1) < 4.5 * math.sqrt(1 / (2 * draws * n_modes))
    assert abs(got_e.mean() / cond - 1) < 4.5 * math.sqrt(1 / (draws * n_modes))
    np.testing.assert_array_equal(acc[0], 0.0)             # mass has no noise


def test_zero_amplitudes_and_no_noise_give_the_same_run_bit_for_bit(tmp_path):
    # factors 0: the noise is drawn and multiplied by zero, adding exact zeros to the increments
    grid = make_grid([10.0, 10.0], (16, 16))
    state = initial.with_modes(grid, [dict(k=0.6283185307179586, rho=0.01, w_perp=0.02)])
    finals = []
    for fl in (None, nz.Noise(0.05, stress=0.0, heat=0.0, seed=4)):
        pde = ConfinedGasPDE(0.9, 1e-3, fluctuations=fl)
        _, final, _ = run(pde, state, 2.0, tmp_path / f"{fl is None}.h5", solver="fluctuating", adaptive=False,
                          dt=0.05, progress=False)
        finals.append(final.data)
    np.testing.assert_array_equal(finals[0], finals[1])


def test_same_seed_same_run_bit_for_bit_and_another_seed_differs(tmp_path):
    grid = make_grid([10.0, 10.0], (16, 16))
    state = initial.with_modes(grid, [dict(k=0.6283185307179586, w_perp=0.02)])
    finals = []
    for i, seed in enumerate((7, 7, 8)):
        pde = ConfinedGasPDE(0.9, 1e-3, fluctuations=nz.Noise(0.005, seed=seed))
        _, final, _ = run(pde, state, 1.0, tmp_path / f"{i}.h5", solver="fluctuating", adaptive=False,
                          dt=0.05, progress=False)
        finals.append(final.data)
    np.testing.assert_array_equal(finals[0], finals[1])
    assert np.abs(finals[0] - finals[2]).max() > 1e-4      # noise of order sqrt(n* h/dV) ~ 0.01


def test_deterministic_part_is_second_order_in_time():
    # no noise: the Crank-Nicolson/Heun scheme against a fine-step run of itself; halving the step
    # divides the error by ~4 (order 2: ratio in [3, 5.5], the pre-asymptotic range of a
    # nonlinear mode of amplitude 0.2)
    grid = make_grid([10.0, 10.0], (16, 16))
    u0 = initial.with_modes(grid, [dict(k=0.6283185307179586, rho=0.2, w_perp=0.2),
                                   dict(k=[0.0, 0.6283185307179586], w_par=0.1)]).data
    pde = ConfinedGasPDE(0.8, 1e-3)
    pde.reference.extend(10.0)
    stepper = Stepper(pde, grid)

    def final(h):
        x, u, t = stepper.disc.deviation_spectrum(u0), u0, 0.0
        for _ in range(round(2.0 / h)):
            x, u = stepper.step(x, u, t, h)
            t += h
        return u

    ref = final(0.0125)
    err = [np.abs(final(h) - ref).max() for h in (0.2, 0.1, 0.05)]
    assert 3.0 < err[0] / err[1] < 5.5 and 3.0 < err[1] / err[2] < 5.5, err


def test_grids_with_too_few_particles_per_cell_are_refused():
    # the seed's box (10 l) at n* = 0.05 on 64^2: 0.49 particles a cell
    fl = nz.Noise(0.05)
    with pytest.raises(ValueError, match="particles per cell"):
        fl.check_grid(make_grid([10.0, 10.0], (64, 64)))
    with pytest.warns(UserWarning, match="particles per cell"):
        assert fl.check_grid(make_grid([10.0, 10.0], (32, 32))) == pytest.approx(1.953125)
    assert fl.check_grid(make_grid([10.0, 10.0], (8, 8))) == pytest.approx(31.25)


@pytest.mark.parametrize("kwargs, match", [(dict(density=0.0), "noise.density"), (dict(density=1.0), "noise.density"),
                                           (dict(density=0.05, stress=-1.0), "noise.stress"),
                                           (dict(density=0.05, seed=-1), "noise.seed")])
def test_bad_noise_parameters_are_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        nz.Noise(**kwargs)


def test_fluctuations_need_the_stochastic_solver_and_scheme():
    with pytest.raises(ValueError, match='scheme "fd" has none'):
        ConfinedGasPDE(0.9, 1e-3, scheme="fd", fluctuations=nz.Noise(0.05))
    pde = ConfinedGasPDE(0.9, 1e-3, fluctuations=nz.Noise(0.05))
    state = initial.with_modes(make_grid([10.0, 10.0], (8, 8)), [dict(k=0.6283185307179586, rho=0.01)])
    with pytest.raises(ValueError, match='use solver "fluctuating"'):
        pde.solve(state, 1.0, solver="imex")


def test_scene_noise_table_runs_the_stochastic_solver(tmp_path):
    # [pde.noise] selects the solver and fixed steps; the file records the noise parameters
    scene = dict(alpha=1.0, delta_star0=1e-12, pde=dict(t_end=1.0, box=[2.0, 2.0], grid=[8, 8], progress=False,
                                                        sample_interval=0.5, noise=dict(density=1e-3, seed=3)))
    path = run_scene(scene, tmp_path)
    with h5py.File(path) as f:
        attrs = f["pde"].attrs
        assert attrs["solver"] == "fluctuating" and attrs["status"] == "complete" and not attrs["adaptive"]
        assert attrs["noise_density"] == 1e-3 and attrs["noise_seed"] == 3 and attrs["noise_stress"] == 1.0
        assert np.abs(f["pde/modes/value"][-1]).max() > 0        # the noise moved the tracked mode from rest


def test_band_limited_noise_reaches_only_the_modes_below_k_max():
    # k_max = 1.5 k_min on a 2 l box: the noise goes to |m| <= 1 (k^2 <= 2 k_min^2 < 2.25), the
    # covariance of those modes is that of the full noise (the one-step test's 500 draws, 4.5 sigma)
    pde, grid, u = equilibrium([2.0, 2.0], (8, 8), 1e-3, seed=6)
    full = Stepper(pde, grid)
    pde_band, _, _ = equilibrium([2.0, 2.0], (8, 8), 1e-3, seed=6, k_max=1.5 * math.pi)
    band = Stepper(pde_band, grid)
    draws = 500
    acc = [sum(np.abs(s.increment(u, 0.0, 0.3)) ** 2 for _ in range(draws)) / draws for s in (full, band)]
    k2 = -full.symbols[3]
    inside = (full.disc.mask > 0) & (k2 <= 2.25 * math.pi ** 2) & (k2 > 0)
    outside = (full.disc.mask > 0) & (k2 > 2.25 * math.pi ** 2)
    assert inside.sum() >= 4 and outside.sum() >= 4
    np.testing.assert_array_equal(acc[1][:, outside], 0.0)
    ratio = acc[1][1:, inside].sum() / acc[0][1:, inside].sum()
    assert abs(ratio - 1) < 4.5 * math.sqrt(2 / (draws * inside.sum())), ratio


def test_band_limited_noise_counts_the_particles_of_its_band():
    # the seed's box (10 l, n* = 0.05) on 64^2: 0.49 particles a cell with noise in every mode
    # (refused), but with k_max = 2.7/l only the M lattice vectors |m| <= 2.7 L/(2 pi) carry noise:
    # a cell then fluctuates like V/(n* M) particles
    import warnings

    grid = make_grid([10.0, 10.0], (64, 64))
    m_max = 2.7 * 10.0 / (2 * math.pi)
    m = sum(1 for i in range(-5, 6) for j in range(-5, 6) if 0 < i * i + j * j <= m_max ** 2)
    pde = ConfinedGasPDE(0.9, 1e-3, fluctuations=nz.Noise(0.05, k_max=2.7))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        stepper = Stepper(pde, grid)
    assert pde.fluctuations.particles_per_cell(grid, stepper._band) == pytest.approx(100.0 / (0.05 * m))
    assert m == 60
