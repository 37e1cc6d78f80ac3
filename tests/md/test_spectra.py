"""Fourier components by the non-uniform FFT (confgas.md.spectra) against the direct sums."""

import math

import numpy as np
import pytest

from confgas.analysis.modes import particle_modes
from confgas.md.spectra import Spectra, lattice
from confgas.theory.linear import directions


def _direct(pos, vel, box, m):
    k = 2 * math.pi * np.asarray(m, dtype=float) / box
    phase = np.exp(-1j * pos @ k.T)                     # (N, K)
    v2 = 0.5 * np.sum(vel * vel, axis=1)
    return np.stack([phase.sum(0), vel[:, 0] @ phase, vel[:, 1] @ phase, v2 @ phase], axis=1)


def test_default_tolerance_holds_at_the_sizes_users_run():
    rng = np.random.default_rng(5)
    box, n = 630.0, 20000
    pos, vel = rng.uniform(0, box, (n, 2)), rng.normal(0, 1, (n, 2))
    m = lattice(box, 2 * math.pi / box * 6)
    got, ref = Spectra(box, m)(pos, vel), _direct(pos, vel, box, m)
    assert np.abs(got - ref).max() < 1e-9 * 3 * n   # FINUFFT's relative tolerance on sum |c_j| < 3 N


def test_lattice_is_the_half_plane_within_k_max():
    m = lattice(10.0, 2 * math.pi / 10.0 * 2.5)           # |m| <= 2.5
    assert len(m) == 10 and (m[:, 0] >= 0).all() and not ((m[:, 0] == 0) & (m[:, 1] <= 0)).any()
    assert [tuple(x) for x in m[:2]] == [(1, 0), (0, 1)]  # the axes first, then by |m|
    assert (np.hypot(*m.T) <= 2.5).all()


@pytest.mark.parametrize("eps", [1e-12, 1e-5])
def test_nufft_matches_the_direct_sum(eps):
    """Double precision (1e-12) and single (1e-5, from SINGLE_EPS up), each within its tolerance."""
    rng = np.random.default_rng(3)
    box, n = 40.0, 3000
    pos, vel = rng.uniform(0, box, (n, 2)), rng.normal(0, 1, (n, 2))
    m = lattice(box, 2 * math.pi / box * 9)
    got, ref = Spectra(box, m, eps=eps)(pos, vel), _direct(pos, vel, box, m)
    # FINUFFT's tolerance is relative to sum |c_j| (~ N): eps * 3 N * 10 of margin
    assert np.abs(got - ref).max() < eps * 3 * n * 10
    assert got.dtype == complex
    assert np.abs(ref).max() > 10   # the sums are not trivially small


def test_particle_modes_are_the_projections_of_the_sums():
    rng = np.random.default_rng(4)
    box, n, ell = 30.0, 900, 1.0
    pos, vel = rng.uniform(0, box, (n, 2)), rng.normal(0, 1, (n, 2))
    m = np.array([[1, 0], [0, 1], [2, -1]])
    ks = 2 * math.pi * m / box * ell
    got = particle_modes(pos, vel, box, ks, ell)
    temp = 0.5 * np.mean(np.sum(vel**2, axis=1))
    w, theta = vel / math.sqrt(2 * temp), np.sum(vel**2, axis=1) / (2 * temp) - 1
    for i, k in enumerate(ks):
        phase = np.exp(-1j * pos @ (k / ell))
        par, perp = directions(k)
        ref = 2 * np.array([phase.mean(), (w @ par * phase).mean(), (w @ perp * phase).mean(), (theta * phase).mean()])
        # the default tolerance 1e-9 is relative to sum |c_j| (< 3 N here): amplitudes (2/N) sum within 6e-9
        np.testing.assert_allclose(got[i], ref, atol=1e-8)
    with pytest.raises(ValueError, match="lattice"):
        particle_modes(pos, vel, box, ks * 1.01, ell)


def test_threads_change_the_cost_not_the_result():
    # FINUFFT with 2 OpenMP threads against 1 (the default): the same transform to its tolerance (1e-9 of
    # sum |c_j| ~ N per mode, x10 margin as for the direct-sum checks); a thread count < 1 is refused by name
    rng = np.random.default_rng(2)
    pos, vel = rng.uniform(0, 40.0, (3000, 2)), rng.normal(size=(3000, 2))
    m = lattice(40.0, 1.5)
    one, two = Spectra(40.0, m)(pos, vel), Spectra(40.0, m, threads=2)(pos, vel)
    assert np.max(np.abs(one - two)) < 10 * 1e-9 * 3000 * 3
    with pytest.raises(ValueError, match="threads"):
        Spectra(40.0, m, threads=0)
