"""Kinetic-theory checks of the MD: Enskog collision rate, Haff's law, the Delta-model steady
state (docs/theory.md#homogeneous-state, docs/theory.md#steady-state, docs/checkpoints.md), and detection of inelastic
collapse."""

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from confgas.errors import UnphysicalStateError
from confgas.md import EDMD
from confgas.md.observables import sample
from confgas.theory import steady_state


def temperature(sim):
    return 0.5 * np.mean(np.sum(sim.velocities**2, axis=1))


def mean_and_error(values, blocks=10):
    """Mean and standard error from block averages (blocks longer than the correlation time)."""
    b = np.asarray(values)[: len(values) // blocks * blocks].reshape(blocks, -1).mean(axis=1)
    return b.mean(), b.std(ddof=1) / math.sqrt(blocks)


def test_elastic_collision_rate_is_enskog():
    """nu = 2 n sigma sqrt(pi T / m) chi, chi = (1 - 7 phi/16)/(1 - phi)^2 (Henderson; exact to
    < 1e-4 at phi = 0.04). 1e5 collisions give a 0.4 % standard error; we allow 3 of them."""
    n, N = 0.05, 5000
    sim = EDMD.random(N, n, 1.0, seed=2, alpha=1.0)
    sim.run(5 * N // 2)  # relax the random initial pair correlation
    rates = []
    for _ in range(20):
        t0 = sim.time
        sim.run(N // 2)
        rates.append(1.0 / (sim.time - t0))  # N/2 collisions = one collision per particle
    phi = math.pi * n / 4
    enskog = 2 * n * math.sqrt(math.pi * temperature(sim)) * (1 - 7 * phi / 16) / (1 - phi) ** 2
    mean, err = mean_and_error(rates, 20)
    assert abs(mean / enskog - 1) < 3 * err / enskog
    assert abs(mean / enskog - 1) < 0.015  # and the test is sharp: chi - 1 = 6.5 %


def test_dense_elastic_pressure_is_the_hard_disk_equation_of_state():
    """At n = 0.5 (phi = 0.39) the virial pressure p = n T + sum sigma K/(2 A t) of elastic disks against
    Henderson's 1 + 2 phi chi, which is within 0.2 % of the hard-disk virial series (B2..B10) there:
    4 runs of 2000 disks over 100 collisions per disk give a 0.1 % standard error; 4 s.e. + 0.3 %."""
    n, N, zs = 0.5, 2000, []
    for seed in range(4):
        sim = EDMD.random(N, n, 1.0, seed=seed, alpha=1.0)
        sim.run(20 * N // 2)
        t0, T = sim.time, temperature(sim)
        log = sim.run(100 * N // 2, record_events=True)
        virial = np.sum(np.abs(log.g_n))   # elastic impulse K = |g_n| (m = sigma = 1)
        zs.append(1 + virial / (2 * (N / n) * (sim.time - t0)) / (n * T))
    phi = math.pi * n / 4
    z_henderson = 1 + 2 * phi * (1 - 7 * phi / 16) / (1 - phi) ** 2
    mean, err = np.mean(zs), np.std(zs, ddof=1) / 2
    assert mean == pytest.approx(z_henderson, abs=4 * err + 0.003 * z_henderson)
    assert abs(mean - 1) > 1.5   # the test is a dense one: p* = 2.76


def test_haff_law_per_collision():
    """Delta = 0: dT/dtau = -(1 - alpha^2)/2 T c(a2), c = (1 + 3a2/16)/(1 - a2/16) (each collision
    removes (1 - alpha^2) T on average, <g_n^2>_coll = 4T for a Maxwellian; N/2 collisions per
    unit tau). At alpha = 0.7, a2_HCS = 0.002, so c = 1.0005. Random walk of ln T:
    std = (1 - alpha^2) sqrt(tau / 2N) = 0.6 % at N = 20000, tau = 5; tolerance 2 %.
    Dilute gas, n = 0.01 (measured deviation +0.7 % at tau = 5): the law neglects velocity
    correlations, and at n = 0.05 the gas cools slower, by 1.5-1.9 % at tau = 5 and 6-7 % at
    tau = 10 (N = 2000-80000), at n = 0.2 by 4 % and 18 %."""
    alpha, N = 0.7, 20000
    sim = EDMD.random(N, 0.01, 1.0, seed=3, alpha=alpha)
    for tau in range(1, 6):
        sim.run(N // 2)
        assert temperature(sim) == pytest.approx(math.exp(-(1 - alpha**2) / 2 * tau), rel=0.02)


def test_homogeneous_cooling_follows_theory():
    """T(tau) through the 1e7-fold cooling of the Delta model against the theory's homogeneous
    state (docs/theory.md#homogeneous-state: dD/ds = zeta* D/2 with the normal-solution a2, tau(s) from the collision
    rate), in a dilute (n = 0.01) small box that keeps the shear mode stable (k_min l = 2.8 >
    k_perp). Mean of ln T over 8 runs; tolerance 3 standard errors + 2 %. (At n = 0.05 the MD
    lags behind by about 2 collisions per particle: T is 24 % high at tau = 25, 77 % at 50.)"""
    from confgas.theory import homogeneous

    N, taus = 500, np.array([5, 10, 25, 50, 75, 100, 150])
    log_t = np.empty((8, len(taus)))
    for seed in range(8):
        sim = EDMD.random(N, 0.01, 1.0, seed=seed, alpha=0.7, delta=1e-4)
        for i, tau in enumerate(taus):
            sim.run(tau * N // 2 - sim.collisions)
            log_t[seed, i] = math.log(temperature(sim))
    s = np.linspace(0.0, 80.0, 8001)
    theory = homogeneous(0.7, 1e-4 / math.sqrt(2.0), s)
    expected = np.log(np.interp(taus, theory.tau, theory.T_ratio))
    err = log_t.std(axis=0, ddof=1) / math.sqrt(len(log_t))
    assert np.all(np.abs(log_t.mean(axis=0) - expected) < 3 * err + 0.02)


@pytest.fixture(scope="module")
def steady_run():
    """alpha = 0.7, Delta = 1e-4 v0(0)/sqrt 2, N = 500: T falls 1e7-fold, steady by tau ~ 150.
    Samples every tau from 150 to 400."""
    N, v0 = 500, math.sqrt(2 * 1.0)  # v0(0) = sqrt(2 T(0))
    sim = EDMD.random(N, 0.05, 1.0, seed=1, alpha=0.7, delta=1e-4 * v0 / math.sqrt(2))
    sim.run(150 * N // 2)
    samples = []
    for _ in range(250):
        sim.run(N // 2)
        samples.append(sample(sim.positions, sim.velocities, sim.box))
    return sim, samples


def test_steady_temperature(steady_run):
    """T_st/T(0) = (Delta*(0)/Delta*_st)^2 = 9.6884e-8 (docs/checkpoints.md; the seed quotes 9.7e-8).
    Standard error about 0.4 %; tolerance 3 %. The a2 = 0 value 9.432e-8 is 2.7 % off."""
    _, samples = steady_run
    st = steady_state(0.7)
    expected = (7.0710678e-5 / st.delta_star) ** 2
    assert expected == pytest.approx(9.6884e-8, rel=1e-4)
    mean, err = mean_and_error([s["temperature"] for s in samples])
    assert err < 0.01 * expected
    assert mean == pytest.approx(expected, rel=0.03)


def test_steady_a2(steady_run):
    """a2_st = -0.0800855 in the first Sonine approximation (docs/theory.md#sonine-coefficient-a2,
    docs/checkpoints.md). MD gives -0.094 ... -0.103
    (errors 0.001-0.004) for N = 500-2000 and n = 0.01-0.05, so it is not a density effect:
    the first-Sonine value is off by ~0.015, beyond the statistical error. The next coefficient is
    not small (a3 = -0.049(2) at n = 0.01), which is where the truncation error comes from.
    Tolerance: 3 standard errors (~0.012) plus that 0.015 (and a3 must be clearly negative)."""
    _, samples = steady_run
    mean, err = mean_and_error([s["a2"] for s in samples])
    assert err < 0.006
    assert abs(mean - steady_state(0.7).a2) < 3 * err + 0.015
    a3, err3 = mean_and_error([s["a3"] for s in samples])
    assert a3 + 3 * err3 < -0.02


def test_first_sonine_reference_by_monte_carlo():
    """The reference a2_st is the first-Sonine root of the fourth-moment balance. A direct Monte
    Carlo of the collision integrals with f0 = phi_M (1 + a2 S2), using the rule (2.1)-(2.2) in
    reduced units, reproduces docs/theory.md#sonine-coefficient-a2's ratio B0/B1 at (alpha, Delta*_st) = (0.7,
    0.22717): the
    MD-theory gap of test_steady_a2 is the Sonine truncation, not a wrong coefficient.
    4e6 sampled collisions give an error of ~1e-3 on the ratio; tolerance 4e-3."""
    from confgas.theory import closed_forms as cf

    alpha, d = 0.7, steady_state(0.7).delta_star
    rng = np.random.default_rng(0)
    c1, c2 = rng.normal(scale=math.sqrt(0.5), size=(2, 4_000_000, 2))  # phi_M = exp(-c^2)/pi
    theta = rng.uniform(0, 2 * math.pi, len(c1))
    s_hat = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    g_n = np.sum((c1 - c2) * s_hat, axis=1)
    kick = (0.5 * (1 + alpha) * g_n - d)[:, None] * s_hat
    x1, x2 = np.sum(c1**2, axis=1), np.sum(c2**2, axis=1)
    y1, y2 = np.sum((c1 - kick) ** 2, axis=1), np.sum((c2 + kick) ** 2, axis=1)
    rate = np.where(g_n < 0, -g_n, 0.0)  # collision rate ~ |g . sigma_hat| for approaching pairs
    h4 = rate * (y1**2 + y2**2 - x1**2 - x2**2)  # change of c^4 per collision
    s2 = (x1**2 / 2 - 2 * x1 + 1) + (x2**2 / 2 - 2 * x2 + 1)  # linear-in-a2 weight of f0 f0
    assert -h4.mean() / (h4 * s2).mean() == pytest.approx(-cf.b0(alpha, d) / cf.b1(alpha, d), abs=4e-3)


def test_momentum_conserved_through_cooling(steady_run):
    sim, samples = steady_run
    p = np.array([s["momentum"] for s in samples])
    assert np.abs(p).max() < 1e-12 * sim.N


def test_inelastic_collapse_is_detected():
    """Delta = 0, alpha = 0.1, n = 0.3: a cluster collapses within ~1 collision per particle.
    The run must stop with a clear error instead of hanging."""
    sim = EDMD.random(1000, 0.3, 1.0, seed=1, alpha=0.1)
    with pytest.raises(UnphysicalStateError, match="inelastic collapse"):
        sim.run(10**7)
    assert sim.tau < 10


def test_delta_prevents_collapse():
    """The same gas with Delta > 0 keeps running: the kick 2 Delta always separates a pair, so
    20 000 collisions (where Delta = 0 collapses within ~1 per particle) take a finite, growing
    time and leave a positive temperature; no two disks overlap."""
    sim = EDMD.random(1000, 0.3, 1.0, seed=1, alpha=0.1, delta=1e-3)
    sim.run(10_000)
    t_half = sim.time
    sim.run(10_000)
    assert 0 < t_half < sim.time < np.inf
    assert 0 < np.mean(np.sum(sim.velocities ** 2, axis=1)) < np.inf
    d = sim.positions[:, None, :] - sim.positions[None, :, :]
    d -= sim.box * np.round(d / sim.box)
    r2 = np.sum(d ** 2, axis=-1) + np.eye(len(d)) * 1e9
    assert r2.min() > 1 - 1e-9   # sigma = 1; a pair that just collided sits at 1 up to round-off


def test_seed_run_transverse_mode_grows_then_decays():
    """The seed's run (Sec. 4: alpha = 0.7, n = 0.05, N = 2000, Delta = 1e-4 v0(0)/sqrt 2).
    Linear theory (3.1) at k_min = 0.628 (k_perp(0) = 1.21) predicts growth by ~230 up to
    tau ~ 72, then decay. In MD (8 seeds surveyed) the larger of the two transverse components
    |u_x,perp|, |u_y,perp| peaks at 1000-1400 (thermal noise ~ 30) at tau = 90-130 and is back
    below 100 by tau = 240-310; T over tau = 300-400 is within 0.3 % of T_st."""
    N = 2000
    sim = EDMD.random(N, 0.05, 1.0, seed=1, alpha=0.7, delta=1e-4)
    perp, temps = [], []
    for tau in range(1, 401):
        sim.run(N // 2)
        obs = sample(sim.positions, sim.velocities, sim.box)
        perp.append(max(np.hypot(*obs["modes"]["ux_ky"]), np.hypot(*obs["modes"]["uy_kx"])))
        temps.append(obs["temperature"])
        if tau % 25 == 0:  # clustered configurations: still no overlap
            assert not cKDTree(sim.positions, boxsize=sim.box).query_pairs(1.0 - 1e-9)
    perp = np.array(perp)
    peak = int(np.argmax(perp))
    assert perp[peak] > 20 * 30 and 50 < peak < 200
    assert perp[350:].max() < 0.15 * perp[peak]
    assert np.mean(temps[300:]) == pytest.approx(9.6884e-8, rel=0.02)


def test_gas_at_rest_stops_with_a_clear_error():
    pos = np.array([[1.0, 1.0], [3.0, 3.0]])
    with pytest.raises(UnphysicalStateError, match="no further event: every disk is at rest"):
        EDMD(pos, np.zeros((2, 2)), 10.0).run(1)
