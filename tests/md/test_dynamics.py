"""Collision-by-collision checks of the event loop against an independent brute-force search,
and the conservation laws of the rule (2.1)-(2.2)."""

import itertools
import os

import numpy as np
import pytest
from scipy.spatial import cKDTree

from confgas.md import EDMD, kernels, random_state

# images up to 5 boxes away: the relative flight before a collision is ~ a few mean free paths
# (l = 1/n = 6.7 at n = 0.15, box >= 4.5), far below 5 boxes
IMAGES = np.array(list(itertools.product(range(-5, 6), repeat=2)), dtype=float)


def brute_force(pos, vel, box, alpha, delta, n_coll):
    """O(N^2) event search over 121 periodic images; all disks move together."""
    pos, vel = pos.copy(), vel.copy()
    i, j = np.triu_indices(len(pos), 1)
    t, events = 0.0, []
    for _ in range(n_coll):
        dr = (pos[i] - pos[j])[:, None, :] + box * IMAGES[None]  # (pairs, images, 2)
        dv = (vel[i] - vel[j])[:, None, :]
        b = np.sum(dr * dv, axis=-1)
        dv2 = np.sum(dv * dv, axis=-1)
        c = np.sum(dr * dr, axis=-1) - 1.0
        disc = b * b - dv2 * c
        with np.errstate(invalid="ignore", divide="ignore"):
            # smaller root written as c / (-b + sqrt(disc)): no cancellation for near contacts
            dt = np.where((b < 0) & (disc > 0), c / (-b + np.sqrt(disc)), np.inf)
        k, image = np.unravel_index(np.argmin(dt), dt.shape)
        assert np.isfinite(dt[k, image]) and abs(IMAGES[image]).max() < 5
        t += dt[k, image]
        pos += vel * dt[k, image]
        sig = pos[i[k]] - pos[j[k]] + box * IMAGES[image]
        sig /= np.linalg.norm(sig)  # sigma_hat from 2 (= j) to 1 (= i)
        g_n = (vel[i[k]] - vel[j[k]]) @ sig
        vel[i[k]] += -0.5 * (1 + alpha) * g_n * sig + delta * sig  # (2.1)
        vel[j[k]] += +0.5 * (1 + alpha) * g_n * sig - delta * sig  # (2.2)
        events.append((t, i[k], j[k]))
    return np.array(events)


@pytest.mark.parametrize("n", [4, 7, 12, 30])
@pytest.mark.parametrize("alpha, delta", [(1.0, 0.0), (0.7, 0.2), (0.3, 1.0)])
def test_matches_brute_force(n, alpha, delta):
    """Free-running comparison. Round-off grows chaotically, by roughly 10x per collision per
    particle (measured: 2e-9 after 10 collisions per disk at N = 4), so we compare the first
    5 collisions per disk (at most 20 collisions) at rtol 1e-9."""
    pos, vel, box = random_state(n, 0.15, 1.0, seed=n)
    n_coll = min(20, 5 * n // 2)
    ref = brute_force(pos, vel, box, alpha, delta, n_coll)
    log = EDMD(pos, vel, box, alpha=alpha, delta=delta).run(n_coll, record_events=True)
    np.testing.assert_array_equal(log.i, ref[:, 1])
    np.testing.assert_array_equal(log.j, ref[:, 2])
    np.testing.assert_allclose(log.time, ref[:, 0], rtol=1e-9)


@pytest.mark.parametrize("n, density", [(4, 0.15), (30, 0.15), (30, 0.5), (60, 0.5)])
@pytest.mark.parametrize("alpha, delta", [(1.0, 0.0), (0.7, 0.2)])
def test_each_event_matches_brute_force(n, density, alpha, delta):
    """Collision by collision from the engine's own state (no chaotic growth): each next event
    is the brute-force one, its time within a few ulp of the flight time; also at n = 0.5
    (phi = 0.39), where a cell holds about one disk and a disk has several neighbours in reach."""
    pos, vel, box = random_state(n, density, 1.0, seed=n)
    sim = EDMD(pos, vel, box, alpha=alpha, delta=delta)
    for _ in range(20):
        t0 = sim.time
        (t_ref, i_ref, j_ref), = brute_force(sim.positions, sim.velocities, sim.box, alpha, delta, 1)
        log = sim.run(1, record_events=True)
        assert (log.i[0], log.j[0]) == (i_ref, j_ref)
        assert log.time[0] - t0 == pytest.approx(t_ref, rel=1e-11, abs=1e-12 * t0)


def test_energy_change_and_momentum_per_collision():
    alpha, delta = 0.7, 0.3
    sim = EDMD.random(60, 0.2, 1.0, seed=3, alpha=alpha, delta=delta)
    p0 = sim.velocities.sum(axis=0)
    for _ in range(300):
        v_before = sim.velocities
        log = sim.run(1, record_events=True)
        i, j = log.i[0], log.j[0]
        d = sim.positions[i] - sim.positions[j]
        d -= sim.box * np.round(d / sim.box)
        assert np.linalg.norm(d) == pytest.approx(1.0, abs=1e-9)  # at contact
        g_n = (v_before[i] - v_before[j]) @ (d / np.linalg.norm(d))
        assert g_n < 0 and g_n == pytest.approx(log.g_n[0], rel=1e-9)
        de = 0.5 * np.sum(sim.velocities**2 - v_before**2)
        expected = 0.25 * ((alpha**2 - 1) * g_n**2 - 4 * alpha * delta * g_n + 4 * delta**2)
        assert de == pytest.approx(expected, rel=1e-9, abs=1e-12)
        # momentum: round-off of a few ulp of the speeds per collision
        np.testing.assert_allclose(sim.velocities.sum(axis=0), p0, atol=1e-12)


def test_no_overlap_while_cooling_and_clustering():
    """A cooling run (T falls ~ 1e3-fold) with synchronisations in between: snapshots never
    show two disks closer than sigma (up to round-off of the positions)."""
    sim = EDMD.random(400, 0.1, 1.0, seed=5, alpha=0.7, delta=1e-3, sync_every=3000)
    for _ in range(20):
        sim.run(2000)
        pairs = cKDTree(sim.positions, boxsize=sim.box).query_pairs(1.0 - 1e-9)
        assert not pairs, f"overlapping pairs {sorted(pairs)[:3]} at tau = {sim.tau}"
    assert 0.5 * np.mean(np.sum(sim.velocities**2, axis=1)) < 1e-2
    np.testing.assert_allclose(sim.velocities.sum(axis=0), 0.0, atol=1e-12)


def test_elastic_energy_and_momentum_over_many_collisions():
    """alpha = 1, Delta = 0 over 1e5 collisions and 5 synchronisations: energy and momentum
    drift only by accumulated round-off (~ sqrt(1e5) ulp)."""
    sim = EDMD.random(1000, 0.05, 1.0, seed=9, sync_every=20_000)
    e0, p0 = np.sum(sim.velocities**2), sim.velocities.sum(axis=0)
    sim.run(100_000)
    assert np.sum(sim.velocities**2) == pytest.approx(e0, rel=1e-12)
    np.testing.assert_allclose(sim.velocities.sum(axis=0), p0, atol=1e-11)


def test_kernel_cache_is_stamped_with_collision_source():
    """confgas.md drops stale Numba caches of the kernels when collision.py (inlined by
    run_events) changes: the stamp next to the cache hashes kernels.py and collision.py."""
    import hashlib
    from pathlib import Path

    from confgas.md import collision, kernels

    cache_dir = Path(kernels.run_events._cache._cache_path)
    stamp = cache_dir / "confgas-kernels.sha1"
    if not stamp.exists() and not os.access(cache_dir, os.W_OK):
        pytest.skip("read-only Numba cache")
    sources = Path(kernels.__file__).read_bytes() + Path(collision.__file__).read_bytes()
    assert stamp.read_text() == hashlib.sha1(sources).hexdigest()


def test_calendar_far_events_and_jumps_give_the_exact_sequence():
    """Three head-on pairs on separate lines y = 5, 15, 30 of a 40 x 40 box (no other contacts):
    elastic, so each pair exchanges velocities and meets again around the torus after
    (L - 2 sigma)/|relative speed|. The slow pair collides at 8/2e-3 = 4000 while the bucket
    width (from the median event time at t = 0) is ~0.24 with 16 slots: almost every event lies
    beyond the calendar's horizon (overflow list, jumps to its earliest event). Times to 1e-12:
    round-off of a few hundred flights of length <= 40."""
    pos = np.array([[5, 5], [6.5, 5], [5, 15], [6.5, 15], [20, 30], [29, 30]], dtype=float)
    vel = np.array([[1, 0], [-1, 0], [0.5, 0], [-0.5, 0], [1e-3, 0], [-1e-3, 0]])
    sim = EDMD(pos, vel, 40.0, cell_size=10.0, sync_every=10**9)
    fast = [(0.25 + 19 * k, 0, 1) for k in range(211)]   # relative speed 2: 0.5/2, then 38/2
    medium = [(0.5 + 38 * k, 2, 3) for k in range(106)]  # relative speed 1
    expected = sorted(fast + medium + [(4000.0, 4, 5)])
    log = sim.run(len(expected), record_events=True)
    np.testing.assert_array_equal(np.c_[log.i, log.j], [(i, j) for _, i, j in expected])
    np.testing.assert_allclose(log.time, [t for t, _, _ in expected], rtol=1e-12)


@pytest.mark.parametrize("factor", [1e-3, 1e3])
def test_calendar_retimes_a_bad_bucket_width_without_changing_the_sequence(factor):
    """A bucket width 1000x too small (most events in the overflow, hundreds of empty buckets per
    event) or too large (all events in a few long sorted buckets) sets only the cost: the
    collisions are those of an untouched run, bit for bit. The gas cools 1000-fold in these
    100 collisions per disk, so both runs re-time their calendars as they go (kernels.retime),
    and the bad one ends within the 2x band that the re-timing keeps around the untouched one's."""
    pos, vel, box = random_state(400, 0.05, 1.0, seed=3)
    ref = EDMD(pos, vel, box, alpha=0.7, delta=0.01, sync_every=10**9)
    sim = EDMD(pos, vel, box, alpha=0.7, delta=0.01, sync_every=10**9)
    f, k, _, bucket, cal, dt = sim._st
    dt[0] *= factor
    kernels.refile_all(f, k, bucket, cal, dt)
    a, b = ref.run(20_000, record_events=True), sim.run(20_000, record_events=True)
    np.testing.assert_array_equal(np.c_[a.i, a.j], np.c_[b.i, b.j])
    np.testing.assert_array_equal(a.time, b.time)
    assert 0.5 < dt[0] / ref._st[5][0] < 2.0
    assert sim.event_counts["retimes"] > 0 and ref.event_counts["retimes"] > 0


def test_renumbering_leaves_the_trajectory_bit_for_bit():
    """Renumbering the disks (kernels.renumber: rows moved, every stored slot number relabelled)
    only moves memory: after a random renumbering mid-run the collisions, positions and velocities
    are those of the run left alone, bit for bit (cooling and clustering, syncs in between)."""
    ref = EDMD.random(500, 0.08, 1.0, seed=6, alpha=0.7, delta=1e-3, sync_every=4000)
    ref.run(1234)
    sim = EDMD.from_state(ref.get_state())
    sim.renumber(np.random.default_rng(0).permutation(sim.N))
    logs = [s.run(15_000, record_events=True) for s in (ref, sim)]
    for name in ("time", "i", "j", "g_n"):
        np.testing.assert_array_equal(getattr(logs[0], name), getattr(logs[1], name))
    np.testing.assert_array_equal(ref.positions, sim.positions)
    np.testing.assert_array_equal(ref.velocities, sim.velocities)


def test_cell_crossings_per_collision_follow_the_mean_free_path():
    """An elastic gas crosses 8 lambda/(pi w) cell walls per collision (each disk crosses 4/(pi w)
    walls of a square grid of side w per unit path, E|cos| + E|sin| = 4/pi, and a collision ends
    two free paths) with the Enskog mean free path lambda = 1/(2 sqrt 2 n chi). At n = 0.05
    Henderson's chi (1.065) is right to < 0.1 %; 2e5 collisions bring ~1e6 crossings, whose count
    scatters by ~0.3 % (paths between collisions are independent to a few %): 1.5 % tolerance."""
    from confgas.theory.enskog import CONTACT_VALUES, packing_fraction

    density = 0.05
    sim = EDMD.random(4000, density, 1.0, seed=8, cell_size=2.5)
    sim.run(20_000)
    before = sim.event_counts["crossings"]
    sim.run(200_000)
    per_collision = (sim.event_counts["crossings"] - before) / 200_000
    chi = CONTACT_VALUES["henderson"].chi(packing_fraction(density))
    mean_free_path = 1 / (2 * np.sqrt(2) * density * chi)
    w = sim.box / sim._geo[1]
    assert per_collision == pytest.approx(8 * mean_free_path / (np.pi * w), rel=0.015)
