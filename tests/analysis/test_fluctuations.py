"""Fluctuations of the homogeneous state, MD against FH (confgas.analysis.fluctuations)."""

import math

import h5py
import numpy as np
import pytest

from confgas.analysis import fluctuations as fl
from confgas.analysis.scene import run_scene
from confgas.theory.enskog import structure_factor_zero


def test_hard_disk_compressibility_has_the_second_virial_coefficient():
    # S(0) = 1 - 2 B2 n + O(n^2) with B2 = pi sigma^2/2 for disks (independent of the EOS used); the
    # expansion's next term is 6.6 phi^2 = 4.1 n^2, i.e. a relative 1.3 n on (1 - S0)/n: bound 2 n
    for n in (1e-4, 1e-3, 1e-2):
        assert (1 - structure_factor_zero(n)) / n == pytest.approx(math.pi, rel=2 * n)
    assert structure_factor_zero(0.05) == pytest.approx(0.8528, abs=1e-4)   # the value docs/fluctuations.md quotes


def test_wavevectors_half_plane_sorted_with_the_axes_first():
    ks = fl.wavevectors(dict(N=2000, density=0.05, harmonics=2))
    k0 = 2 * math.pi / 10.0
    assert len(ks) == 12 and np.allclose(ks[:2], [[k0, 0], [0, k0]])
    assert np.all(np.diff(np.hypot(*ks.T)) >= -1e-12)
    assert not any(np.allclose(a, -b) for i, a in enumerate(ks) for b in ks[i:])   # no k with its -k


@pytest.mark.parametrize("change, match", [(dict(harmonics=4), "outside the band"),
                                           (dict(fh=dict(grid=[64, 64])), "particles per cell"),
                                           (dict(tau_run=2.0), "at least 4 samples"),
                                           (dict(alphas=[1.2]), "fluctuations.alphas"),
                                           (dict(fh=dict(scheme="fd")), "fluctuations.fh.scheme")])
def test_bad_tables_are_refused_before_anything_runs(change, match):
    with pytest.raises(ValueError, match=match):
        fl.check(change)


@pytest.mark.filterwarnings("ignore:grid .* particles per cell")   # 8.3 per cell on the 6^2 grid
def test_small_equilibrium_scene_end_to_end(tmp_path):
    # alpha = 1, 300 disks: the layout of fluctuations.h5, and physics that holds at any density:
    # MD velocities are Maxwellian and uncorrelated with positions, so S_w = 1/2 at every k (within
    # 5 standard errors over the seeds; the error from 8 seeds of 150 samples each is ~5 %)
    scene = dict(name="t", fluctuations=dict(alphas=[1.0], N=300, seeds=8, tau_equil=10.0, tau_run=150.0,
                                             harmonics=1, lag_max=2.0, executor="serial",
                                             fh=dict(grid=[6, 6], seeds=2, s_equil=5.0, dt=0.2)))
    run_scene(scene, tmp_path)
    with h5py.File(tmp_path / "fluctuations.h5") as h5:
        assert h5["k"].shape == (4, 2)
        g = h5["alpha1"]
        for key in ("s_md", "s_md_err", "s_fh", "s_fh_err", "ratio", "ratio_err"):
            assert g[key].shape == (4, 4) and np.all(np.isfinite(g[key][()])), key
        assert g["c_md"].shape == g["c_theory"].shape == (len(g["lag_s"]), 4)
        s_w, err = g["s_md"][:, 1:3], g["s_md_err"][:, 1:3]
        assert np.all(np.abs(s_w - 0.5) < 5 * err + 0.01), (s_w, err)
        np.testing.assert_allclose(g["c_md"][0], 1.0)          # normalised at lag 0
        np.testing.assert_allclose(g["c_theory"][0], 1.0, atol=1e-9)
        np.testing.assert_allclose(g["c_theory_enskog"][0], 1.0, atol=1e-9)
        # rates per shell of equal |k| (here |k| = k_min and sqrt(2) k_min); the theories' rows exact eigenvalues
        assert h5.attrs["rate_sources"] == "md,fh,dilute,enskog"
        assert g["k_shells"].shape == (2,) and g["rates"].shape == g["rates_err"].shape == (2, 4, 4)
        assert np.all(np.isfinite(g["rates"][:, 2:])) and np.all(g["rates_err"][:, 2:] == 0)
    assert (tmp_path / "fluctuations.png").exists() and "alpha = 1" in (tmp_path / "fluctuations.md").read_text()


@pytest.mark.filterwarnings("ignore:grid .* particles per cell")
def test_an_fh_run_that_goes_unphysical_keeps_its_samples(tmp_path):
    # 4.7 particles per cell (8^2 on the 300-disk box): Gaussian tails drive a cell to N or T <= 0
    # within a few s (measured 0.8-1.5 for three seeds); the run is kept as "stopped" with its samples
    # up to STOP_MARGIN before the stop (here few or none)
    fh = dict(fl.DEFAULTS["fh"], grid=[8, 8], s_equil=0.0, dt=0.1)
    ks = fl.wavevectors(dict(N=300, density=0.05, harmonics=1))
    path = fl.fh_run(tmp_path, alpha=1.0, N=300, density=0.05, seed=0, fh=fh, s_run=400.0, s_sample=0.25, ks=ks)
    with h5py.File(path) as h5:
        assert h5.attrs["status"] == "stopped" and "<= 0" in h5.attrs["error"]
        s_stop, s = h5.attrs["s_stop"], h5["s"][()]
        assert s_stop < 400.0 and np.all(s <= s_stop - fl.STOP_MARGIN)
        assert h5["amplitudes"].shape == (len(s), len(ks), 4)


def test_reduce_reports_fh_as_nan_when_every_fh_run_stopped_early(tmp_path):
    # synthetic runs: MD amplitudes of known variance; FH runs with too few samples (stopped at once)
    sec = fl.check(dict(N=2000, seeds=2, harmonics=1, lag_max=2.0, tau_run=100.0))
    ks = fl.wavevectors(sec)
    rng = np.random.default_rng(0)
    md, fh = [], []
    for i in range(2):
        amps = (rng.normal(size=(100, len(ks), 4)) + 1j * rng.normal(size=(100, len(ks), 4))) * 0.02
        md.append(tmp_path / f"md{i}.h5")
        with h5py.File(md[-1], "w") as h5:
            h5["amplitudes"], h5["a2"], h5["temperature"] = amps, np.zeros(100), np.ones(100)
        fh.append(tmp_path / f"fh{i}.h5")
        with h5py.File(fh[-1], "w") as h5:
            h5.attrs.update(status="stopped", s_stop=3.0)
            h5["s"], h5["amplitudes"] = np.arange(2) * 0.4, amps[:2]
    res = fl.reduce(sec, 1.0, md, fh, ks)
    assert res["fh_runs"] == 0 and np.all(np.isnan(res["s_fh"])) and list(res["fh_stops"]) == [3.0, 3.0]
    # S = N <|A|^2>/4 with <|A|^2> = 2 x 0.02^2: 0.4; each entry a mean of 100 exponential variates per
    # run, 2 runs (7 % relative scatter): 5 sigma
    np.testing.assert_allclose(res["s_md"], 0.4, rtol=0.35)


def test_an_fh_run_in_the_weno_scheme_takes_its_stochastic_solver(tmp_path):
    # fh.scheme = "weno": the face noise with ssp-rk3-rkl2, adaptive steps; 18.7 particles a cell (4^2 on the
    # 300-disk box), no stop within s = 5; 21 samples (s = 1, 1.25, ..., 6), the sampled modes fluctuate
    fh = dict(fl.DEFAULTS["fh"], grid=[4, 4], scheme="weno", s_equil=1.0)
    ks = fl.wavevectors(dict(N=300, density=0.05, harmonics=1))
    path = fl.fh_run(tmp_path, alpha=1.0, N=300, density=0.05, seed=0, fh=fh, s_run=5.0, s_sample=0.25, ks=ks)
    with h5py.File(path) as h5:
        assert h5.attrs["status"] == "complete"
        amps = h5["amplitudes"][()]
    with h5py.File(tmp_path / "pde.h5") as h5:
        assert h5["pde"].attrs["solver"] == "ssp-rk3-rkl2" and h5["pde"].attrs["adaptive"]
    assert amps.shape == (21, len(ks), 4) and np.all(np.abs(amps).std(axis=0) > 0)
