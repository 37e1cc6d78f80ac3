"""MD at finite density (confgas.analysis.enskog_md): the measured pressure and contact value of elastic
disks against the hard-disk equation of state, and the scene's bookkeeping."""

import math

import h5py
import numpy as np
import pytest

from confgas.analysis import enskog_md as em
from confgas.theory import enskog


def test_bad_tables_are_refused():
    with pytest.raises(ValueError, match="enskog_md.densities"):
        em.check({"densities": [0.5]})
    with pytest.raises(ValueError, match="unknown keys"):
        em.check({"density": 0.1})
    with pytest.raises(ValueError, match="enskog_md.seeds"):
        em.check({"seeds": 1})


@pytest.mark.parametrize("n", [0.25, 0.5])
def test_elastic_disks_have_the_hard_disk_pressure_and_contact_value(tmp_path, n):
    """The pressure and contact value of elastic disks against the hard-disk fluid's, up to the
    engine's highest density (n = 0.5, phi = 0.39), where Henderson's chi is within 0.16 % of
    Luding's more accurate form (chi - phi^3/(128 (1 - phi)^4))."""
    seeds = 4
    vals = []
    for i in range(seeds):
        (tmp_path / f"s{i}").mkdir()
        path = em.state_run(tmp_path / f"s{i}", alpha=1.0, density=n, N=500, seed=i, tau_equil=10, tau_measure=60,
                            samples=6)
        vals.append(em.state_values(path))
    f = enskog.density_factors(n)
    for key, theory in (("pressure", 1 + 2 * f.phi * f.chi), ("chi", f.chi), ("g_contact", f.chi)):
        x = np.array([v[key] for v in vals])
        se = x.std(ddof=1) / math.sqrt(seeds)
        # statistical error of 4 seeds (4 s.e.), plus Henderson's accuracy (0.5 % of p* - 1 at phi = 0.2,
        # docs/enskog.md#contact-value) and the finite-N shift of the contact value (O(1/N) = 0.2 %)
        assert x.mean() == pytest.approx(theory, abs=4 * se + 0.005 * (theory - 1) + 0.002 * theory), key
    # the static contact value from the positions: random placement is an ideal gas's (g = 1) and the
    # shells' straight line is exact for a linear g(r)
    rng = np.random.default_rng(0)
    g = em.contact_correlation(rng.uniform(0, 100, (20000, 2)), 100.0, 2.0)
    assert np.allclose(g, 1.0, atol=0.05)   # ~1200-6000 pairs per shell: 3 % at most
    w = np.asarray(em.SHELLS)
    mean_r = (2 / 3) * ((1 + w) ** 3 - 1) / ((1 + w) ** 2 - 1) - 1
    assert em.contact_value(1.3 - 2.0 * mean_r) == pytest.approx(1.3, abs=1e-12)
    # elastic disks conserve energy: T stays at its start value 1 (rounding only)
    assert all(v["T"] == pytest.approx(1.0, abs=1e-9) for v in vals)


def test_scene_writes_one_row_per_point(tmp_path):
    sec = dict(alphas=[0.8, 1.0], densities=[0.2], N=300, seeds=2, tau_equil=5, tau_measure=10, samples=4, eta_N=300,
               eta_seeds=2, harmonics=[1], eta_samples=6, efolds=0.5, executor="serial")
    path = em.run_scene({"enskog_md": sec}, tmp_path)
    with h5py.File(path, "r") as h5:
        assert sorted(k for k in h5 if k.startswith("alpha")) == ["alpha0.8_n0.2", "alpha1_n0.2"]
        assert "eta" in h5["alpha0.8_n0.2"].attrs and "eta" in h5["alpha1_n0.2"].attrs
    table = (tmp_path / "enskog_md.md").read_text()
    assert table.count("| 0.8 | 0.2 |") == 1 and table.count("| 1 | 0.2 |") == 1
    assert (tmp_path / "enskog_md.png").stat().st_size > 0
    em.run_scene({"enskog_md": sec}, tmp_path)   # resumes: every task is skipped
    assert '"skipped"' in (tmp_path / "enskog_md" / "tasks.json").read_text()
