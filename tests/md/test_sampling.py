"""One-pass observables, buffered run files (bounded loss on a hard kill, bit-for-bit resume) and
reuse of a finished trajectory by its fingerprint."""

import subprocess
import sys
import textwrap

import h5py
import numpy as np
import pytest

from confgas.md import EDMD
from confgas.md.observables import MODES, cos_sin_2pi, sample, unpack
from confgas.md.scene import run_scene


def test_table_cos_sin_matches_the_library():
    """Table entries are correctly rounded and the rotation by |d| <= pi/1024 adds a few ulp; the
    reference's own argument 2 pi u carries a rounding error of ~eps 2 pi |u|: both within
    4 eps (1 + 2 pi |u|), also outside [0, 1)."""
    u = np.random.default_rng(0).uniform(-2.0, 3.0, 20_000)
    got = np.array([cos_sin_2pi(v) for v in u])
    tol = 4 * np.finfo(float).eps * (1 + 2 * np.pi * abs(u))
    assert np.all(abs(got[:, 0] - np.cos(2 * np.pi * u)) <= tol)
    assert np.all(abs(got[:, 1] - np.sin(2 * np.pi * u)) <= tol)


def test_one_pass_observables_match_their_definitions():
    """(4.1)-(4.6), T, a2, a3 written out with numpy; only the summation order differs (rtol 1e-12)."""
    rng = np.random.default_rng(1)
    n, box = 700, 30.0
    pos, vel = rng.uniform(0, box, (n, 2)), rng.normal(0.1, 1.3, (n, 2))
    obs = sample(pos, vel, box)
    t = np.sum(vel**2) / (2 * n)
    c2 = np.sum(vel**2, axis=1) / (2 * t)
    assert obs["temperature"] == pytest.approx(t, rel=1e-12)
    assert obs["a2"] == pytest.approx(np.mean(c2**2) / 2 - 1, rel=1e-12)
    # a3 sums terms of both signs to a small value: bound the rounding by the summed magnitudes,
    # n eps mean|term| (a loop's worst case; numpy's pairwise sum is below it), with a factor 4
    terms = 1 - 3 * c2 + 1.5 * c2**2 - c2**3 / 6
    a3_tol = 4 * n * np.finfo(float).eps * np.mean(np.abs(terms))
    assert obs["a3"] == pytest.approx(np.mean(terms), rel=0, abs=a3_tol)
    np.testing.assert_allclose(obs["momentum"], vel.sum(axis=0), rtol=1e-12)
    k_r = 2 * np.pi * pos / box
    fields = {"ux": vel[:, 0] / np.sqrt(2 * t), "uy": vel[:, 1] / np.sqrt(2 * t), "n": np.ones(n), "theta": c2 - 1}
    for name in MODES:
        field, direction = name.split("_k")
        phase = k_r[:, "xy".index(direction)]
        want = [np.sum(fields[field] * np.cos(phase)), np.sum(fields[field] * np.sin(phase))]
        np.testing.assert_allclose(obs["modes"][name], want, rtol=1e-12, atol=1e-11, err_msg=name)


def test_engine_observables_are_those_of_its_state():
    """EDMD.observables works on the lazily advanced, internally ordered state: same values as
    sample() of the public positions and velocities up to summation order (1e-12)."""
    sim = EDMD.random(400, 0.05, 1.0, seed=3, alpha=0.8, delta=0.01)
    sim.run(1234)
    got, want = unpack(sim.observables()), sample(sim.positions, sim.velocities, sim.box)
    for name in ("temperature", "a2", "a3"):
        assert got[name] == pytest.approx(want[name], rel=1e-12)
    for name in MODES:
        np.testing.assert_allclose(got["modes"][name], want["modes"][name], rtol=1e-10, atol=1e-10)


SCENE = {"N": 100, "density": 0.05, "alpha": 0.8, "delta_star0": 1e-3, "seed": 5, "tau_max": 10,
         "sample_every": 0.5, "checkpoint_every": 4, "flush_every": 3}
HARD_KILL = """
import os, sys
from pathlib import Path
from confgas.md import EDMD
from confgas.md.scene import run_scene
calls, original = [0], EDMD.run
def run(self, *args, **kwargs):
    calls[0] += 1
    if calls[0] > {runs}:
        os._exit(9)  # no Python cleanup: buffered samples are lost
    return original(self, *args, **kwargs)
EDMD.run = run
run_scene({{"md": {scene}}}, Path(sys.argv[1]), progress=False)
"""


def test_hard_kill_loses_at_most_flush_every_samples_and_resumes_bit_for_bit(tmp_path):
    """flush_every = 3, killed after 11 of 21 samples (tau 0..5, past the tau = 4 checkpoint): the
    file holds every sample up to the last full block (9), i.e. at most 3 are lost; the restart
    from the checkpoint gives the uninterrupted file bit for bit."""
    reference = run_scene({"md": SCENE}, tmp_path / "ref", progress=False)
    script = textwrap.dedent(HARD_KILL.format(runs=11, scene=repr(SCENE)))
    done = subprocess.run([sys.executable, "-c", script, str(tmp_path / "cut")], capture_output=True, text=True)
    assert done.returncode == 9, done.stderr
    with h5py.File(tmp_path / "cut" / "md.h5.part") as h5:
        kept = len(h5["observables/temperature/value"])
    assert 11 - 3 <= kept < 11 and kept == 9  # blocks of 3, and the flush before the tau = 4 checkpoint (sample 9)
    path = run_scene({"md": SCENE}, tmp_path / "cut", restart=True, progress=False)
    with h5py.File(reference) as ref, h5py.File(path) as new:
        def compare(name, obj):
            if isinstance(obj, h5py.Dataset) and not name.startswith("parameters"):
                np.testing.assert_array_equal(new[name][()], obj[()], err_msg=name)
        ref.visititems(compare)


def test_figures_reuse_a_finished_trajectory_by_fingerprint(tmp_path, monkeypatch):
    first = run_scene({"md": {**SCENE, "plots": ["fig5"], "name": "a"}}, tmp_path / "a", progress=False)
    calls = []
    monkeypatch.setattr(EDMD, "run", lambda self, *a, **k: calls.append(1))
    # same data, other figures, name and buffering: drawn from the first file, nothing run
    path = run_scene({"md": {**SCENE, "plots": ["fig6", "fig8"], "name": "b", "flush_every": 7}},
                     tmp_path / "b", progress=False, reuse=[tmp_path / "b", tmp_path / "a"])
    assert path == first and not calls
    assert (tmp_path / "b" / "fig6.png").exists() and (tmp_path / "b" / "fig8.png").exists()
    # another seed is another trajectory: it runs (the patched, inert run), though a file sits in "a"
    path = run_scene({"md": {**SCENE, "seed": 6}}, tmp_path / "c", progress=False, reuse=[tmp_path / "a"])
    assert calls and path == tmp_path / "c" / "md.h5"
