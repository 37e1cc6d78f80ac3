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
        np.testing.assert_allclose(converted, direct, rtol=1e-12, atol=1e-14)


def test_bad_direction():
    with pytest.raises(ValueError, match="direction"):
        modes.from_md_observables({}, 10, "z")
