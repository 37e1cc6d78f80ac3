"""The MD ensemble as one labelled dataset (confgas.analysis.md_ensemble)."""

import math

import h5py
import numpy as np
import pytest

from confgas.analysis import md_ensemble as me
from confgas.analysis.modes import particle_modes
from confgas.md import EDMD

SEC = dict(seeds=3, N=2000, tau_max=4.0, sample_every=1.0, k_max=1.5, executor="serial")


def test_dataset_is_labelled_and_holds_each_members_modes(tmp_path):
    path = me.run_scene({"md_ensemble": SEC}, tmp_path)
    with h5py.File(path, "r") as h5:
        data = h5["amplitudes"]
        assert [d.label for d in data.dims] == ["seed", "tau", "k", "field", "part"]
        assert data.shape[:2] == (3, 5) and data.shape[3:] == (4, 2)
        np.testing.assert_array_equal(h5["tau"][()], [0, 1, 2, 3, 4])
        first = data[1, 0, :, :, 0] + 1j * data[1, 0, :, :, 1]
        ks = h5["k_vector"][()]
    assert (np.hypot(*ks.T) <= 1.5 + 1e-12).all() and len(ks) == 10   # |m| <= 2.39: 10 in the half plane
    # seed 1's first sample is the random start of EDMD.random with that seed (independent of the executor)
    sec = me.check(SEC)
    sim = EDMD.random(sec["N"], sec["density"], T0=1.0, seed=1, alpha=sec["alpha"],
                      delta=sec["delta_star0"] * math.sqrt(2))
    ref = particle_modes(sim.positions, sim.velocities, sim.box, ks, 1 / sec["density"])
    np.testing.assert_allclose(first, ref, atol=1e-12)   # the same arithmetic on the same state
    da = me.read_ensemble(path)
    assert da.dims == ("seed", "tau", "k", "field") and list(da.coords["field"].values) == ["rho", "w_par",
                                                                                         "w_perp", "theta"]
    me.run_scene({"md_ensemble": SEC}, tmp_path)        # a rerun reuses every member
    assert '"skipped"' in (tmp_path / "md_ensemble" / "tasks.json").read_text()


def test_bad_tables_are_refused():
    with pytest.raises(ValueError, match="k_max"):
        me.check({"k_max": 0.01})
    with pytest.raises(ValueError, match="unknown keys"):
        me.check({"sample": 1})
