"""Grid convergence of the spontaneous comparison (:mod:`confgas.analysis.convergence`)."""

import h5py
import numpy as np
import pytest

from confgas.analysis import convergence, spontaneous
from confgas.analysis.modes import FIELDS

W = FIELDS.index("w_perp")


def test_dissolve_time_is_the_half_decay_after_the_peak():
    """max n/n_H = 1 + 4 exp(-(s - 5)^2/4): the excess falls below half its peak at
    s = 5 + 2 sqrt(ln 2) = 6.665 (first sample after it on a 0.01 grid); a second cluster of
    excess 3 at s = 10 moves it to 10 + 2 sqrt(ln(3/2)) = 11.274; a run whose clusters never
    decay gives its end."""
    s = np.arange(0, 20, 0.01)
    one = 4 * np.exp(-(s - 5) ** 2 / 4)
    got = convergence.dissolve_time(s, 1 + one)
    assert 5 + 2 * np.sqrt(np.log(2)) <= got < 5 + 2 * np.sqrt(np.log(2)) + 0.011
    got = convergence.dissolve_time(s, 1 + one + 3 * np.exp(-(s - 10) ** 2 / 4))
    assert 10 + 2 * np.sqrt(np.log(1.5)) - 0.011 < got < 10 + 2 * np.sqrt(np.log(1.5)) + 0.011
    assert convergence.dissolve_time(s, 1 + s) == s[-1]


def test_first_departures_and_grid_difference():
    """Departure: the first index where |model - md| exceeds the noise, -1 if never; the grid
    difference is the max over s <= s_stop only, in units of the scale."""
    md = np.zeros((5, 2))
    model = np.array([[0, 0], [0.05, 0], [0.2, 0], [0, 0], [0.3, 0.01]])
    assert list(spontaneous.first_departures(model, md, np.array([0.1, 0.1]))) == [2, -1]
    s = np.arange(5.0)
    assert list(convergence.grid_difference(model, md, s, 2.0, 0.5)) == [0.4, 0.0]


def synthetic_record(n, s, eps, n_max=3.0):
    """A run record of :func:`convergence.read_case` whose w_perp (both directions) is
    sin(s/4) (1 + eps) and whose clusters peak at s = 5."""
    modes = np.zeros((len(s), 2, 4), dtype=complex)
    modes[:, :, W] = (np.sin(s / 4) * (1 + eps))[:, None]
    extremes = np.stack([0.5 + 0.1 * eps + 0 * s, 1 + (n_max - 1) * np.exp(-(s - 5) ** 2 / 4)], axis=1)
    return dict(s_pde=s, modes=modes, extremes_time=s, extremes=extremes, status="complete", wall=1.0,
                cpu=1.0, steps=10 * n, k=2 * np.pi / 10.0)         # box 10 l


def test_compare_reports_the_differences_between_successive_grids(tmp_path):
    """Three synthetic grids whose w_perp differs by 4 % and 1 % of the amplitude: the table's
    differences are those fractions of the finer run's peak |w_perp| (the difference taken until
    the clusters dissolve, the peak over the whole run), departures from an MD at zero are equal (all cross the noise at the same s), the
    relative differences of min T/T_H follow the synthetic 0.1 eps; the table and figure are
    written."""
    s = np.linspace(0, 20, 201)
    records = {32: synthetic_record(32, s, 0.05), 64: synthetic_record(64, s, 0.01), 128: synthetic_record(128, s, 0.0)}
    md = np.zeros((len(s), 2, 4), dtype=complex)
    runs, pairs = convergence.compare(records, md, s, 2000)
    assert [(p["coarse"], p["fine"]) for p in pairs] == [(32, 64), (64, 128)]
    s_stop = convergence.dissolve_time(s, records[128]["extremes"][:, 1])
    ratio = np.abs(np.sin(s[s <= s_stop] / 4)).max() / np.abs(np.sin(s / 4)).max()   # peak until s_stop / peak
    assert pairs[1]["diff"][:, W] == pytest.approx(0.01 * ratio, rel=1e-9)
    assert pairs[0]["diff"][:, W] == pytest.approx(0.04 * ratio / 1.01, rel=1e-9)
    assert np.all(pairs[0]["departure"] == 0)
    assert pairs[1]["t_min"] == pytest.approx(0.001 / 0.5, rel=1e-9)
    assert runs[128]["peak_w_perp"] == pytest.approx(np.abs(np.sin(s / 4)).max(), rel=1e-12)
    # the densest cell (n/n_H = 3) on 128^2 of a box of 10 l: side 10/128 l, local length unit l/3
    assert runs[128]["cell_per_l"] == pytest.approx(10 / 128 * 3.0, rel=1e-12)
    results = {1: (s, md, runs, pairs)}
    text = convergence.markdown(results)
    assert "| 1 | 64^2 - 128^2 |" in text and "| 1 | 128^2 | complete |" in text
    convergence.plot(results, tmp_path / "c.png")
    assert (tmp_path / "c.png").stat().st_size > 10_000


def test_run_convergence_refuses_bad_input(tmp_path):
    """One grid cannot be compared; cfl outside (0, 1] and bad spontaneous keys are refused
    before anything runs."""
    with pytest.raises(ValueError, match="grids"):
        convergence.run_convergence(tmp_path, grids=(64,))
    with pytest.raises(ValueError, match="cfl"):
        convergence.run_convergence(tmp_path, grids=(16, 32), cfl=1.5)
    with pytest.raises(ValueError, match="tau_start"):
        convergence.run_convergence(tmp_path, grids=(16, 32), spontaneous_table={"tau_start": 500})
    assert not any(tmp_path.iterdir())
    with pytest.raises(ValueError, match="no complete runs"):
        convergence.run_convergence(tmp_path, grids=(16, 32), run=False)


@pytest.mark.slow
def test_tiny_convergence_study(tmp_path):
    """N = 500 disks (harmonics 2) to tau = 20 on 16^2 and 24^2: both runs complete, the files
    are written (the run files reused by a second call with run=False), and the grids agree within
    the 5 % goal (measured 0.0-0.2 %: the coarse-grained start has |k| <= 2 k_min, resolved on
    both grids; clusters barely form by tau = 20)."""
    table = dict(N=500, harmonics=2, tau_max=20)
    out = convergence.run_convergence(tmp_path, seeds=(1,), grids=(16, 24), spontaneous_table=table)
    runs, pairs = out[1]
    assert all(r["status"] == "complete" for r in runs.values())
    assert pairs[0]["diff"].max() < convergence.GOAL
    for name in ("convergence.h5", "convergence.md", "convergence.png"):
        assert (tmp_path / name).exists()
    with h5py.File(tmp_path / "convergence.h5") as h5:
        assert h5["seed1/n16_n24/diff"].shape == (2, 4)
    stamp = (tmp_path / "seed1" / "n24" / "pde.h5").stat().st_mtime
    again = convergence.run_convergence(tmp_path, seeds=(1,), grids=(16, 24), spontaneous_table=table, run=False)
    assert (tmp_path / "seed1" / "n24" / "pde.h5").stat().st_mtime == stamp
    assert np.array_equal(again[1][1][0]["diff"], pairs[0]["diff"])


@pytest.mark.slow
def test_tiny_convergence_study_with_the_enskog_model(tmp_path):
    """The same study with the Enskog PDE beside the dilute one in one folder: the MD runs are shared, the Enskog
    runs reach the same MD time (their s_end on the MD's clock, chi times the PDE's), their files are their own,
    and they differ from the dilute runs while the grids agree within the goal."""
    table = dict(N=500, harmonics=2, tau_max=20)
    dilute = convergence.run_convergence(tmp_path, seeds=(1,), grids=(16, 24), spontaneous_table=table)
    md = tmp_path / "seed1" / "md" / "md.h5"
    stamp = md.stat().st_mtime
    enskog = convergence.run_convergence(tmp_path, seeds=(1,), grids=(16, 24), spontaneous_table=table,
                                         model="enskog")
    assert md.stat().st_mtime == stamp
    runs, pairs = enskog[1]
    assert all(r["status"] == "complete" for r in runs.values()) and pairs[0]["diff"].max() < convergence.GOAL
    assert runs[24]["s_end"] == pytest.approx(dilute[1][0][24]["s_end"], rel=1e-9)
    assert np.abs(runs[24]["modes"] - dilute[1][0][24]["modes"]).max() > 1e-3
    with h5py.File(tmp_path / "seed1" / "n24" / "pde_enskog.h5") as h5:
        assert h5["pde"].attrs["clock"] == pytest.approx(1.0649, abs=1e-4)
    assert (tmp_path / "convergence_enskog.md").exists() and (tmp_path / "convergence.md").exists()
    with pytest.raises(ValueError, match="model"):
        convergence.run_convergence(tmp_path, grids=(16, 24), model="boltzmann")
