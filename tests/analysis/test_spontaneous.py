"""Coarse-graining and the spontaneous-fluctuation comparison."""

import h5py
import numpy as np
import pytest

from confgas.analysis import load_scene, modes, run_scene
from confgas.analysis.coarse import coarse_grain
from confgas.md.initial import ImposedMode, random_state


def test_coarse_graining_keeps_totals_and_modes():
    pos, vel, box = random_state(3000, 0.05, 1.0, 4, ImposedMode("w_perp", 0.2, "x"))
    rho, wx, wy, theta = coarse_grain(pos, vel, box, (32, 32), 3)
    t0 = 0.5 * np.mean(np.sum(vel**2, axis=1))
    n = 1 + rho
    # k = 0 terms: mass, momentum and kinetic energy of the box are exact (grid means of
    # band-limited fields are exact on a grid finer than the band)
    assert n.mean() == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose([(n * wx).mean(), (n * wy).mean()], 0.0, atol=1e-12)
    e = n * ((1 + theta) * t0 + t0 * (wx**2 + wy**2))      # n (T + u^2/2) with u = w sqrt(2 T0)
    assert e.mean() == pytest.approx(t0, rel=1e-12)
    # the k_min mode of the density field is the particles' own (band-limited fields are exact)
    from confgas.pde.model import make_grid
    from confgas.pde.modes import mode_amplitude

    grid = make_grid([box, box], [32, 32])
    k = [2 * np.pi / box, 0.0]
    want = modes.particle_modes(pos, vel, box, [k], 1.0)[0]
    # (particle_modes' NUFFT has a tolerance 1e-9 relative to sum |c_j|: 2e-9 on an amplitude of a density sum)
    assert mode_amplitude(rho, grid, k) == pytest.approx(want[0], abs=1e-8)
    # velocity: primitive u = p/n differs from p at second order (rho_k ~ 0.05 x w ~ 0.2)
    assert mode_amplitude(wy, grid, k) == pytest.approx(want[2], abs=0.02)
    assert abs(want[2] - 0.2) < 0.08          # the imposed mode, within thermal noise


def test_coarse_graining_bad_input():
    pos, vel, box = random_state(200, 0.05, 1.0, 0)
    with pytest.raises(ValueError, match="harmonics"):
        coarse_grain(pos, vel, box, (32, 32), 0)
    with pytest.raises(ValueError, match="grid finer"):
        coarse_grain(pos, vel, box, (8, 8), 4)


def test_spontaneous_scene_reduced(tmp_path):
    sc = load_scene("compare_spontaneous")
    sc["spontaneous"].update(N=1000, tau_max=20, tau_start=5, harmonics=2, pde={"grid": [32, 32]}, snapshots=[15])
    out = run_scene(sc, tmp_path)
    with h5py.File(out / "run.h5") as h5:
        g = h5["compare/spontaneous"]
        s = g["s"][()]
        for d in ("x", "y"):
            md, pde, lin = (g[f"k_{d}/{key}"][()] for key in ("md", "pde", "linear"))
            # the PDE starts from the MD's k_min amplitudes through the coarse-grained fields:
            # exact for rho, second order for the others
            assert abs(pde[0, 0] - md[0, 0]) < 1e-9
            np.testing.assert_allclose(pde[0], md[0], atol=0.03)
            assert np.all(np.isfinite(g[f"k_{d}/rms_pde"][()]))
            # the Enskog PDE starts from the same fields (its clock s/chi is 0 there too) and then differs
            enskog = g[f"k_{d}/pde_enskog"][()]
            np.testing.assert_allclose(enskog[0], pde[0], atol=1e-12)
            assert np.abs(enskog - pde).max() > 1e-3 and np.all(np.isfinite(g[f"k_{d}/rms_pde_enskog"][()]))
            assert np.all(np.isfinite(pde)) and np.all(np.isfinite(enskog))   # complete runs: to the MD's end
        assert g.attrs["chi"] == pytest.approx(1.0649, abs=1e-4)   # Henderson's chi at n = 0.05
    assert s[0] == 0 and np.all(np.diff(s) > 0)
    assert "first s" in (out / "compare_spontaneous_spontaneous.md").read_text()
    with h5py.File(out / "run.h5") as h5, h5py.File(out / "md" / "md.h5") as md:
        # the MD's densest ~1 l cell at the snapshot, counted independently here (box 1000/0.05 = 141 sigma)
        pos = md["particles/all/position/value"][-1]
        box = float(md["particles/all/box/edges"][0])
        cells = round(box * 0.05)
        ix, iy = (np.floor(np.mod(pos, box) / (box / cells)).astype(int).T)
        counts = np.bincount(ix * cells + iy, minlength=cells * cells)
        assert h5["compare/spontaneous/md_densest_cell"][0] == pytest.approx(counts.max() / (1000 / cells**2))
    assert (out / "compare_spontaneous_snapshots.png").stat().st_size > 10_000


@pytest.mark.parametrize("patch, match", [
    (dict(tau_start=5.25, sample_every=0.5), "multiple of sample_every"),
    (dict(tau_start=10, snapshots=[5]), "snapshots"),
    (dict(tau_start=200), "tau_start"),
    (dict(pde={"scheme": "fv", "solver": "imex"}), 'use solver "runge-kutta"'),
    (dict(pde_models=["enskog", "enskog"]), "at most once"),
    (dict(pde_models=["boltzmann"]), "pde_models"),
    (dict(sonine=4), "sonine"),
    (dict(time_axis="clock"), "time_axis"),
])
def test_bad_spontaneous_scenes(patch, match):
    sc = load_scene("compare_spontaneous")
    sc["spontaneous"].update(patch)
    with pytest.raises(ValueError, match=match):
        load_scene(sc)


def test_a_stopped_pde_is_compared_as_far_as_it_got(tmp_path, monkeypatch):
    """An Enskog run that leaves the Enskog gas (here Henderson's phi_max lowered to 0.05: phi_H = 0.039 at n = 0.05,
    so the first cluster of n/n_H > 1.27 stops it) does not sink the comparison: its curve is NaN after its last
    sample, its departures and rms cover what it reached, the table and the attributes say where and why it stopped; the
    dilute run completes."""
    import dataclasses

    from confgas.theory import enskog

    low = dataclasses.replace(enskog.CONTACT_VALUES["henderson"], phi_max=0.05)
    monkeypatch.setitem(enskog.CONTACT_VALUES, "henderson", low)
    sc = load_scene("compare_spontaneous")
    sc["spontaneous"].update(N=1000, tau_max=20, tau_start=5, harmonics=2, pde={"grid": [32, 32]}, snapshots=[])
    out = run_scene(sc, tmp_path)
    with h5py.File(out / "run.h5") as h5:
        g = h5["compare/spontaneous"]
        s, stop = g["s"][()], g.attrs["pde_enskog_s_end"]
        assert "packing fraction" in g.attrs["pde_enskog_stopped"] and g.attrs["pde_stopped"] == ""
        assert 0 < stop < s[-1] and g.attrs["pde_s_end"] == pytest.approx(s[-1], rel=1e-6)
        enskog = g["k_x/pde_enskog"][()]
        assert np.all(np.isnan(enskog[s > stop * (1 + 1e-9)])) and np.all(np.isfinite(enskog[s <= stop]))
        assert np.all(np.isfinite(g["k_x/rms_pde_enskog"][()]))
    assert "pde_enskog run stopped at s" in (out / "compare_spontaneous_spontaneous.md").read_text()


def test_sonine_and_temperature_axis_reach_the_pde_and_the_theory(tmp_path):
    """``sonine = 3`` builds the PDE's table with three Sonine terms (its run file says so); ``time_axis =
    "temperature"`` maps the MD
    samples by T(tau)/T(tau_start) through the homogeneous theory: s is that map of the MD's own temperatures."""
    from confgas.analysis.md_data import read_md, s_of_temperature

    sc = load_scene("compare_spontaneous")
    sc["spontaneous"].update(N=1000, tau_max=12, tau_start=5, harmonics=2, pde={"grid": [32, 32]}, snapshots=[],
                             pde_models=["dilute"], sonine=3, time_axis="temperature")
    out = run_scene(sc, tmp_path)
    with h5py.File(out / "run.h5") as h5, h5py.File(out / "pde" / "pde.h5") as pde:
        g = h5["compare/spontaneous"]
        assert pde["pde"].attrs["sonine"] == 3 and g.attrs["time_axis"] == "temperature"
        md = read_md(out / "md" / "md.h5")
        after = md.tau >= 5 - 1e-9
        t = md.temperature[after]
        np.testing.assert_allclose(g["s"][()], s_of_temperature(0.7, g.attrs["delta_star_start"], t / t[0]),
                                   rtol=1e-12)


def test_own_clock_inverts_the_runs_kinetic_energy(tmp_path):
    """:func:`spontaneous.own_clock` against a run file whose K(s)/K(0) is known in closed form,
    K = exp(-0.3 s)(1 - 0.02 s): it returns the s of each ratio to the interpolation error of 201 samples
    (O(h^2 K''/K') ~ 1e-4 relative), s = 0 above the start, NaN below the run's last value."""
    from confgas.analysis import spontaneous

    t = np.linspace(0.0, 10.0, 201)
    path = tmp_path / "pde.h5"
    with h5py.File(path, "w") as h5:
        h5["pde/reference/time"] = t
        h5["pde/reference/value"] = np.stack([np.zeros_like(t), np.exp(-0.3 * t)], axis=1)
        totals = np.zeros((len(t), 4))
        totals[:, 3] = 50.0 * (1 - 0.02 * t)
        h5["pde/totals/value"] = totals
    want = np.array([0.5, 2.0, 7.3])
    ratio = np.exp(-0.3 * want) * (1 - 0.02 * want)
    got = spontaneous.own_clock(path, np.concatenate([ratio, [1.2, 0.01]]))
    np.testing.assert_allclose(got[:3], want, rtol=1e-3)
    assert got[3] == 0.0 and np.isnan(got[4])


def test_energy_axis_puts_each_pde_on_its_own_clock(tmp_path):
    """``time_axis = "energy"``: both PDE curves start at the MD's amplitudes (their own s = 0 at tau_start), are
    finite where the run got as cold as the MD."""
    sc = load_scene("compare_spontaneous")
    sc["spontaneous"].update(N=1000, tau_max=12, tau_start=5, harmonics=2, pde={"grid": [32, 32]}, snapshots=[],
                             time_axis="energy")
    out = run_scene(sc, tmp_path)
    with h5py.File(out / "run.h5") as h5:
        g = h5["compare/spontaneous"]
        for curve in ("pde", "pde_enskog"):
            a = g[f"k_x/{curve}"][()]
            assert abs(a[0, 0] - g["k_x/md"][0, 0]) < 1e-9 and np.isfinite(a[: len(a) // 2]).all()


def test_the_comparison_reads_back_as_a_labelled_dataset(tmp_path):
    """``compare/spontaneous`` is written with dimension scales and units; :func:`open_comparison` gives every
    curve over (direction, tau, field) with s on tau, equal to the raw datasets."""
    pytest.importorskip("xarray")
    from confgas.analysis import open_comparison

    sc = load_scene("compare_spontaneous")
    sc["spontaneous"].update(N=1000, tau_max=8, tau_start=5, harmonics=2, pde={"grid": [16, 16]}, snapshots=[],
                             pde_models=["dilute"])
    out = run_scene(sc, tmp_path)
    ds = open_comparison(out / "run.h5")
    assert set(ds.data_vars) >= {"md", "pde", "linear", "linear_enskog", "rms_pde", "first_departure_pde"}
    assert ds["md"].dims == ("direction", "tau", "field") and list(ds.field.values) == ["rho", "w_par", "w_perp",
                                                                                       "theta"]
    assert "docs/modes.md" in ds["pde"].attrs["units"]
    with h5py.File(out / "run.h5") as h5:
        np.testing.assert_array_equal(ds["pde"].sel(direction="y").values, h5["compare/spontaneous/k_y/pde"][()])
        np.testing.assert_array_equal(ds["s"].values, h5["compare/spontaneous/s"][()])
    with pytest.raises(ValueError, match="compare/imposed"):
        open_comparison(out / "run.h5", "imposed")
