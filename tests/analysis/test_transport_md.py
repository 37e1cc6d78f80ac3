"""The MD measurement of eta* (confgas.analysis.transport_md)."""

import math

import numpy as np
import pytest

from confgas.analysis import transport_md as tm
from confgas.theory import steady_state


def test_decay_rate_and_extrapolation_on_synthetic_data():
    rng = np.random.default_rng(0)
    s = np.linspace(0, 40, 41)
    b = 0.1 * np.exp(-0.05 * s) + rng.normal(0, 1e-4, s.size)
    # noise 1e-3 of the amplitude over two e-folds: the fitted rate is good to ~1e-3 relative
    assert tm.decay_rate(s, b) == pytest.approx(0.05, rel=5e-3)
    k2 = np.array([0.1, 0.4, 0.9])
    eta0, err, slope = tm.extrapolate(k2, 0.2 - 0.03 * k2, np.full(3, 1e-3))
    assert eta0 == pytest.approx(0.2, abs=1e-12) and slope == pytest.approx(-0.03, abs=1e-12)
    # three equal errors e: the intercept's error is e sqrt(sum k^4 / (3 sum k^4 - (sum k^2)^2))
    assert err == pytest.approx(1e-3 * math.sqrt(np.sum(k2**2) / (3 * np.sum(k2**2) - np.sum(k2) ** 2)))


def test_enskog_factor():
    # -> 1 in the dilute limit; at n = 0.05 the series 1/chi + 2 phi + (1 + 8/pi) chi phi^2 of Gass
    # (1971) with chi = 1.0649, phi = 0.03927: 1.0235 (hand evaluation)
    assert tm.enskog_viscosity_factor(0.7, 1e-9) == pytest.approx(1.0, abs=1e-8)
    assert tm.enskog_viscosity_factor(1.0, 0.05) == pytest.approx(1.0235, abs=2e-4)
    # the Delta model's inelastic correction is about -0.4 % at alpha = 0.7 (docs/enskog.md)
    assert tm.enskog_viscosity_factor(0.7, 0.05) == pytest.approx(1.0194, abs=5e-4)


def test_check_refuses_bad_input():
    with pytest.raises(ValueError, match="transport_md.alphas"):
        tm.check({"alphas": [1.0]})       # no steady state for elastic disks
    with pytest.raises(ValueError, match="unknown"):
        tm.check({"N_disks": 100})
    with pytest.raises(ValueError, match="transport_md.seeds"):
        tm.check({"seeds": 1})            # errors need two independent runs
    with pytest.raises(ValueError, match="transport_md.steady_densities"):
        tm.check({"steady_densities": [0.0]})


def test_small_md_measurement():
    # a small, fast case: N = 1500 at n = 0.05 (k l = 0.73), alpha = 0.9, four seeds, 1.5 e-folds.
    # A smoke test of the pipeline (units of time and k, the fit, the antithetic pairs): it catches
    # a wrong unit (s vs collisions is a factor 2.5), not percent-level biases; the scene
    # transport_md makes the precision measurement
    sec = tm.check(dict(alphas=[0.9], N=1500, density=0.05, harmonics=[1], amplitude=0.3, seeds=4,
                        tau_equil=20, efolds=1.5, samples=24))
    theory = steady_state(0.9)
    etas = []
    for seed in range(sec["seeds"]):
        r = tm.steady_run(0.9, sec, seed)
        # steady T: started at T = 1 = T_st (first Sonine), it stays within 1 % (the theory is within
        # 0.2 %; 1500 disks fluctuate by ~0.5 % between samples)
        assert abs(r["T"].mean() - 1) < 0.01
        etas.append(tm.member_rate(0.9, sec["efolds"], r["harmonics"][1]) / tm.enskog_viscosity_factor(0.9, 0.05))
    mean, se = np.mean(etas), np.std(etas, ddof=1) / 2
    # one antithetic pair of 1500 disks gives eta* to ~20 % (the spontaneous mode 1/sqrt(N) = 0.026
    # against an amplitude 0.3 decaying to 0.07); 3.5 SE of the mean of four plus 5 % for the k^2
    # (Burnett) shift at k l = 0.73 and the Sonine truncation
    assert abs(mean - theory.y[2]) < 3.5 * se + 0.05 * theory.y[2]
    assert se < 0.15 * theory.y[2]


@pytest.mark.slow
def test_scene_runs_and_resumes(tmp_path):
    # end to end on a tiny case (the theory curves of the figure take about a minute)
    import h5py

    sec = dict(alphas=[0.9], N=400, density=0.05, harmonics=[1, 2], amplitude=0.3, seeds=2, tau_equil=10,
               efolds=1.0, samples=12, steady_densities=[0.02], steady_N=400, steady_seeds=2)
    path = tm.run_scene({"transport_md": sec}, tmp_path)
    with h5py.File(path, "r") as h5:
        g = h5["alpha0.9"]
        assert g["eta_k"].shape == (2,) and g["dilute_T_st"].shape == (2, 3)
        assert h5.attrs["run_time"] > 0
    text = (tmp_path / "transport_md.md").read_text()
    assert text.count("| 0.9 |") == len(tm.THEORY_ORDERS) + 2
    stamp = tm.run_file(tmp_path, 0.9, 0).stat().st_mtime_ns
    tm.run_scene({"transport_md": sec}, tmp_path)            # resumes: nothing recomputed
    assert tm.run_file(tmp_path, 0.9, 0).stat().st_mtime_ns == stamp
