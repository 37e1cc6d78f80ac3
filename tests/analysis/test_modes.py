"""The one mode definition: particle projections against field amplitudes and the MD's sums."""

import numpy as np
import pytest

from confgas.analysis import modes
from confgas.md import observables


def sample_particles(rng, n, box, k, amps):
    """Ideal-gas particles drawn from fields f = Re(A exp(i k.r)) (k in 1/sigma): density by
    rejection, then local Maxwellian velocities with flow w v0 and temperature T(1 + theta)."""
    pos = np.empty((0, 2))
    while len(pos) < n:
        cand = rng.uniform(0, box, (2 * n, 2))
        dens = 1 + np.real(amps["rho"] * np.exp(1j * cand @ k))
        pos = np.vstack([pos, cand[rng.uniform(0, 2, len(cand)) < dens]])
    pos = pos[:n]
    phase = np.exp(1j * pos @ k)
    par, perp = modes.directions(k)
    t_loc = 0.5 * (1 + np.real(amps["theta"] * phase))           # T0 = 1/2, v0 = 1
    flow = np.real(amps["w_par"] * phase)[:, None] * par + np.real(amps["w_perp"] * phase)[:, None] * perp
    vel = flow + rng.normal(size=(n, 2)) * np.sqrt(t_loc)[:, None]
    return pos, vel


def test_particle_projection_recovers_field_amplitudes():
    rng = np.random.default_rng(7)
    n, box = 400_000, 100.0
    k_sigma = 2 * np.pi / box * np.array([2.0, 1.0])
    amps = dict(rho=0.1 + 0.05j, w_par=0.08, w_perp=-0.03j, theta=-0.06 + 0.02j)
    pos, vel = sample_particles(rng, n, box, k_sigma, amps)
    length = box**2 / n
    got = modes.particle_modes(pos, vel, box, [k_sigma * length], length)[0]
    want = np.array([amps[f] for f in modes.FIELDS])
    # statistical error of 2 <f e^{-ikr}>: 2 sqrt(<|f|^2>/n); |f|^2 ~ 1 for theta, 1/2 for w: <= 3e-3;
    # second-order terms (global T includes the flow energy, products of amplitudes): <= 2e-3
    np.testing.assert_allclose(got, want, atol=4 * 3e-3 + 2e-3)


def test_md_observables_convert_to_the_same_amplitudes():
    rng = np.random.default_rng(3)
    n, box = 500, 40.0
    pos = rng.uniform(0, box, (n, 2))
    vel = rng.normal(size=(n, 2))
    obs = observables.sample(pos, vel, box)
    length = box**2 / n
    k_min = 2 * np.pi / box * length
    for direction, k in (("x", [k_min, 0.0]), ("y", [0.0, k_min])):
        direct = modes.particle_modes(pos, vel, box, [k], length)[0]
        converted = modes.from_md_observables(obs["modes"], n, direction)
        # particle_modes takes its sums from the NUFFT, whose tolerance 1e-9 is relative to sum |c_j| (< 3 n
        # here): the amplitudes (2/n) sum agree within 6e-9
        np.testing.assert_allclose(converted, direct, rtol=0, atol=1e-8)


def test_bad_direction():
    with pytest.raises(ValueError, match="direction"):
        modes.from_md_observables({}, 10, "z")


def test_particles_sampled_from_pde_fields_give_the_pde_modes():
    """The particle projection of a PDE state sampled by particles equals the PDE's own mode
    output converted by :func:`modes.from_pde` (lengths in l, T_H = 1/2 so v0_H = 1)."""
    from confgas.pde.initial import with_modes
    from confgas.pde.model import make_grid
    from confgas.pde.modes import mode_amplitudes

    rng = np.random.default_rng(11)
    box = 10.0
    grid = make_grid([box, box], [32, 32])
    k = [2 * np.pi / box, 2 * np.pi / box]
    state = with_modes(grid, [dict(k=k, rho=0.1j, w_par=0.08, w_perp=0.05 - 0.02j, theta=-0.07)])
    n, m, e = state[0].data, state[1].data, state[2].data
    dx = box / 32
    totals = np.array([[n.sum(), m[0].sum(), m[1].sum(), e.sum()]]) * dx * dx
    pde = modes.from_pde(mode_amplitudes(np.concatenate([n[None], m, e[None]]), grid, [k])[None], totals)[0, 0]
    # sample: counts per cell ∝ n, uniform inside the cell, local Maxwellian (T = t/2, u = w)
    count = rng.multinomial(600_000, (n / n.sum()).ravel()).reshape(n.shape)
    ix, iy = np.nonzero(count)
    reps = count[ix, iy]
    cell = np.repeat(np.stack([ix, iy], axis=1), reps, axis=0)
    pos = (cell + rng.uniform(size=cell.shape)) * dx
    w = np.moveaxis(m / n, 0, -1)[cell[:, 0], cell[:, 1]]
    t = (2 * e / n - np.sum((m / n) ** 2, axis=0))[cell[:, 0], cell[:, 1]]
    vel = w + rng.normal(size=w.shape) * np.sqrt(t / 2)[:, None]
    got = modes.particle_modes(pos, vel, box, [k], 1.0)[0]
    # statistical error 2 sqrt(<|f|^2>/N) <= 2.6e-3 (4 sigma: 1e-2); piecewise-constant sampling
    # of each cell changes a mode by (k dx)^2/12 ~ 3e-3 relative; dropped products <= 1e-3
    np.testing.assert_allclose(got, pde, atol=1.2e-2)
    assert abs(got[0] - 0.1j) < 1.2e-2


def test_time_axis_mappings_invert_the_homogeneous_theory():
    import numpy as np

    from confgas.analysis.md_data import s_of_tau, s_of_temperature
    from confgas.theory import homogeneous

    s = np.linspace(0, 30, 7)
    h = homogeneous(0.9, 1e-3, s)
    # both inversions are linear interpolations on a 0.05 grid: error ~1e-4 in s
    np.testing.assert_allclose(s_of_tau(0.9, 1e-3, h.tau), s, atol=2e-3)
    np.testing.assert_allclose(s_of_temperature(0.9, 1e-3, h.T_ratio), s, atol=2e-3)
    with pytest.raises(ValueError, match="not reached"):
        s_of_temperature(0.9, 1e-3, [1.0, 1e-9])     # below the steady plateau T_st/T(0) = 1.6e-4


def test_a_reheating_md_sample_holds_the_clock():
    # near the steady plateau the MD's T fluctuates up (seed 24 of ensemble_spontaneous at tau = 147.5, by 0.2 %):
    # its T(tau)/T(0) must still map to a non-decreasing s (the linear theories refuse a time that runs back)
    from confgas.analysis.md_data import cooling_ratio, s_of_temperature

    ratio = cooling_ratio([2.0, 1.5, 1.6, 1.0, 1.2])
    np.testing.assert_array_equal(ratio, [1.0, 0.75, 0.75, 0.5, 0.5])
    assert np.all(np.diff(s_of_temperature(0.9, 1e-3, ratio)) >= 0)


def test_from_pde_rescales_to_the_kinetic_temperature():
    """A strong shear flow along y (raises the kinetic T by 1/8) plus a w_y and a theta mode along
    x, rho = 0: no product of modes lands on k = (k, 0), so the canonical amplitudes computed
    directly from the fields equal the converted PDE output exactly."""
    from confgas.pde.initial import from_primitives
    from confgas.pde.model import make_grid
    from confgas.pde.modes import mode_amplitude, mode_amplitudes

    box = 10.0
    grid = make_grid([box, box], [16, 16])
    x, y = np.moveaxis(grid.cell_coords, -1, 0)
    k0 = 2 * np.pi / box
    state = from_primitives(grid, 0.0, 0.5 * np.sin(k0 * y), 0.05 * np.sin(k0 * x), 0.1 * np.cos(k0 * x))
    n, m, e = state[0].data, state[1].data, state[2].data
    totals = np.array([[n.sum(), m[0].sum(), m[1].sum(), e.sum()]])
    k = [k0, 0.0]
    got = modes.from_pde(mode_amplitudes(np.concatenate([n[None], m, e[None]]), grid, [k])[None], totals)[0, 0]
    t_ratio = 2 * e.mean()                                    # kinetic T / T_H, flow energy included
    assert t_ratio == pytest.approx(1 + 0.5**2 / 2 + 0.05**2 / 2)
    # the MD's definitions on fields: w = (n/n) u / v0, theta = n (T + u^2/2) / T_kin - 1 - rho
    assert got[2] == pytest.approx(mode_amplitude(m[1] / np.sqrt(t_ratio), grid, k), abs=1e-14)
    assert got[3] == pytest.approx(mode_amplitude(2 * e / t_ratio - 1, grid, k), abs=1e-14)
    assert abs(got[2] - (-0.05j)) > 1e-3      # the rescaling matters: 1/sqrt(1.126)
