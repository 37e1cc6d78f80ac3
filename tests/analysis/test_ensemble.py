"""Ensembles of spontaneous comparisons (confgas.analysis.ensemble)."""

import math

import h5py
import numpy as np

from confgas.analysis import ensemble, load_scene, run_scene


def test_statistics_mean_spread_and_paired_z():
    # PDE = MD + a shift of 0.1 with independent scatter 0.05 per seed: the paired z is
    # 0.1/(0.05/sqrt(seeds)) up to the sample's scatter, 64 seeds: the sample std 1/sqrt(2 x 63) = 8.9 %
    # and the mean 0.05/8/0.1 = 6.3 % relative, together 11 %; bound 4 sigma over the 20 entries
    rng = np.random.default_rng(3)
    md = rng.uniform(0.5, 1.5, (64, 5, 4))
    pde = md + 0.1 + 0.05 * rng.normal(size=md.shape)
    st = ensemble.statistics({"md": md, "pde": pde})
    np.testing.assert_allclose(st["md_mean"], md.mean(axis=0))
    np.testing.assert_allclose(st["pde_spread"], pde.std(axis=0, ddof=1))
    np.testing.assert_allclose(st["z_paired"], 0.1 / (0.05 / math.sqrt(64)), rtol=0.45)


def test_seed_sweep_writes_the_ensemble(tmp_path):
    sc = load_scene("ensemble_spontaneous")
    sc["spontaneous"].update(N=300, tau_max=9, tau_start=5, harmonics=2, pde={"grid": [16, 16]})
    sc["sweep"].update(values=[1, 2, 3], executor="serial")
    out = run_scene(sc, tmp_path)
    with h5py.File(out / "ensemble.h5") as h5:
        assert h5.attrs["seeds"] == 3
        n = len(h5["tau"])
        for d in "xy":
            g = h5[f"k_{d}"]
            assert g["md_mean"].shape == g["z_paired"].shape == (n, 4) and g["peak_md"].shape == (3, 2)
            # the PDE starts from each seed's own k_min density amplitude (coarse-graining is exact there)
            assert abs(g["pde_mean"][0, 0] - g["md_mean"][0, 0]) < 1e-9
    assert "peak |w_perp|" in (out / "ensemble_spontaneous_ensemble.md").read_text()
