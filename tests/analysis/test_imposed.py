"""Imposed-mode comparison: MD ensemble against linear theory (and the PDE) within the MD's
statistical error."""

import h5py
import numpy as np
import pytest

from confgas.analysis import load_scene, run_scene


def scene(**imposed):
    sc = load_scene("compare_imposed")
    sc["imposed"].update(imposed)
    return sc


def check(out, z2_max, snr):
    with h5py.File(out / "run.h5") as h5:
        g = h5["compare/imposed"]
        z2, rms_pde = g["z2_md_vs_linear"][()], g["rms_pde_vs_linear"][()]
        rms_enskog = g["rms_pde_enskog_vs_linear_enskog"][()]
        md, se, lin = g["md_mean"][()], g["md_se"][()], g["linear"][()]
    # MD minus linear theory is noise: its mean squared z-score is ~1 per field (time-correlated
    # samples make it fluctuate; a 10 % error in the shear-mode rate gives z^2 >~ 5 at s ~ 16)
    assert np.all(z2 < z2_max), z2
    # the imposed field is resolved: the signal is far above the noise
    assert np.abs(lin[:, 2]).min() > snr * np.abs(se[:, 2]).max()
    # at amplitude <= 0.1 the PDE differs from linear theory by O(amplitude^2) relative, the Enskog PDE
    # (on its clock s/chi) from the Enskog linear theory likewise
    assert np.all(rms_pde < 0.02) and np.all(rms_enskog < 0.02)
    return md, lin


def test_imposed_mode_fast(tmp_path):
    # reduced: 3 antithetic pairs x N = 1000 up to tau = 10 (s ~ 4), PDE on 16^2; here
    # k = 0.89 > k_perp(0) = 0.757, so the shear mode decays
    out = run_scene(scene(N=1000, seeds=3, tau_max=10, sample_every=1.0, executor="serial", amplitude=0.1,
                          pde={"grid": [16, 16]}), tmp_path)
    md, _ = check(out, z2_max=6.0, snr=3)
    assert (out / "compare_imposed_imposed.png").exists()
    pytest.importorskip("xarray")
    from confgas.analysis import open_comparison
    ds = open_comparison(out / "run.h5", "imposed")     # the labelled layout reads back as the raw datasets
    assert ds["md_mean"].dims == ("tau", "field") and ds["rms_pde_vs_linear"].dims == ("field",)
    np.testing.assert_array_equal(ds["md_mean"].values, md)
    assert "mean z^2" in (out / "compare_imposed_imposed.md").read_text()


@pytest.mark.slow
def test_imposed_mode_full(tmp_path):
    out = run_scene(scene(), tmp_path)   # the packaged scene: 16 pairs x N = 4000, amplitude 0.05
    md, lin = check(out, z2_max=4.0, snr=5)   # measured: min signal / max s.e. = 6.3
    # the shear mode grows (k < k_perp(0)) in MD as in the theory
    assert md[-1, 2].real > 1.3 * md[0, 2].real


def test_unknown_pde_option_is_refused_before_anything_runs(tmp_path):
    with pytest.raises(ValueError, match=r"unknown key 'grdi' in \[imposed\.pde\]; did you mean 'grid'\?"):
        run_scene(scene(N=200, seeds=1, tau_max=1, executor="serial", pde={"grdi": [8, 8]}), tmp_path)
    assert not (tmp_path / "md").exists()


@pytest.mark.parametrize("patch, match", [
    (dict(harmonic=2), "unknown key 'harmonic'"),   # the MD records its modes at k_min only
    (dict(field="velocity"), "imposed.field"),
    (dict(time_axis="wall"), "time_axis"),
    (dict(pde={"scheme": "spectrall"}), "scheme"),
])
def test_bad_imposed_scenes(patch, match):
    with pytest.raises(ValueError, match=match):
        load_scene(scene(**patch))


def test_delta_star0_must_be_below_d_far_for_a_pde(tmp_path):
    sc = scene()
    sc["initial"]["delta_star0"] = 2.0
    with pytest.raises(ValueError, match="delta_star0"):
        load_scene(sc)


def test_an_amplitude_below_the_ensemble_noise_is_flagged():
    import warnings as _w

    from confgas.analysis import imposed
    from confgas.params import HydrodynamicsWarning

    base = dict(N=4000, seeds=1, field="w_perp")
    # one run of 4000 disks: a w_perp mode fluctuates by 2 (1/sqrt 2)/sqrt(4000) = 0.022
    with pytest.warns(HydrodynamicsWarning, match="cannot be measured"):
        imposed.check({**base, "amplitude": 0.01})
    with _w.catch_warnings():
        _w.simplefilter("error", HydrodynamicsWarning)
        imposed.check({**base, "amplitude": 0.1})              # 4.5 standard errors: measurable
        imposed.check({**base, "amplitude": 0.05, "seeds": 16})   # the packaged compare_imposed
