"""Ensembles of spontaneous comparisons (confgas.analysis.ensemble)."""

import math

import h5py
import numpy as np
import pytest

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
            assert g["md_mean"].shape == g["z_paired"].shape == g["z_paired_pde_enskog"].shape == (n, 4)
            assert g["peak_md"].shape == g["peak_pde_enskog"].shape == (3, 2)
            # both PDEs start from each seed's own k_min density amplitude (coarse-graining is exact there)
            for m in ("pde", "pde_enskog"):
                assert abs(g[f"{m}_mean"][0, 0] - g["md_mean"][0, 0]) < 1e-9
        assert h5.attrs["models"] == "md,pde,pde_enskog"
    assert "peak |w_perp| pde_enskog" in (out / "ensemble_spontaneous_ensemble.md").read_text()


def test_a_seed_whose_pde_stopped_is_left_out_and_counted(tmp_path):
    """Run files with a NaN tail (a PDE that stopped) are not averaged: that seed is left out, and counted."""
    tau = np.linspace(0, 10, 6)
    paths = []
    for i in range(3):
        path = tmp_path / f"{i}.h5"
        with h5py.File(path, "w") as h5:
            g = h5.create_group("compare/spontaneous")
            g["tau"] = tau
            for d in "xy":
                for m in ("md", "pde", "pde_enskog"):
                    a = np.full((6, 4), 1.0 + i, dtype=complex)
                    if m == "pde_enskog" and i == 1:
                        a[4:] = np.nan
                    g[f"k_{d}/{m}"] = a
        paths.append(path)
    _, data, stopped = ensemble.collect(paths)
    assert data["x"]["md"].shape == (2, 6, 4) and stopped == {"pde_enskog": 1}
    np.testing.assert_array_equal(data["y"]["pde"][:, 0, 0], [1.0, 3.0])


def test_when_every_seed_stopped_all_are_compared_up_to_the_earliest_stop(tmp_path, caplog):
    """Every seed's PDE stopped (NaN tails from samples 4, 3, 5): all three seeds are kept, cut at the earliest
    stop (3 samples), none counted as left out, and a warning says so; a stop at the first sample is refused."""
    tau = np.linspace(0, 10, 6)
    paths = []
    for i, stop in enumerate((4, 3, 5)):
        path = tmp_path / f"{i}.h5"
        with h5py.File(path, "w") as h5:
            g = h5.create_group("compare/spontaneous")
            g["tau"] = tau
            for d in "xy":
                for m in ("md", "pde"):
                    a = np.full((6, 4), 1.0 + i, dtype=complex)
                    if m == "pde":
                        a[stop:] = np.nan
                    g[f"k_{d}/{m}"] = a
        paths.append(path)
    with caplog.at_level("WARNING"):
        t, data, stopped = ensemble.collect(paths)
    assert data["x"]["pde"].shape == (3, 3, 4) and len(t) == 3 and stopped == {}
    assert np.all(np.isfinite(data["y"]["pde"])) and "earliest stop" in caplog.text
    with h5py.File(paths[1], "a") as h5:
        h5["compare/spontaneous/k_x/pde"][1:] = np.nan
    with pytest.raises(ValueError, match="first sample"):
        ensemble.collect(paths)
