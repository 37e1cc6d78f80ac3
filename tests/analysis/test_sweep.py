"""Sweeps: one full scene run per value, through the executor."""

import json

import h5py
import pytest

from confgas.analysis import load_scene, run_scene


def test_theory_sweep_sets_the_parameter_per_point(tmp_path):
    scene = load_scene("fig4")
    scene["linear"].update(s_max=20.0, samples=5)
    scene["sweep"] = {"parameter": "initial.k", "values": [0.1, 0.3], "executor": "serial"}
    out = run_scene(scene, tmp_path)
    points = json.loads((out / "sweep.json").read_text())["points"]
    assert [p["status"] for p in points] == ["ok", "ok"]
    for i, k in enumerate((0.1, 0.3)):
        with h5py.File(out / "sweep" / f"{i}_{k}" / "run.h5") as h5:
            assert h5["theory/linear"].attrs["k"] == k
    assert (out / "fig4_sweep.png").exists()
    # rerun: finished points are skipped
    run_scene(scene, tmp_path)
    assert [t["status"] for t in json.loads((out / "sweep" / "tasks.json").read_text())] == ["skipped"] * 2


@pytest.mark.parametrize("sweep, match", [
    ({"parameter": "nosuch.k", "values": [1]}, r"no table \[nosuch\]"),
    ({"parameter": "initial.k"}, r"sweep\.values: required"),
    ({"parameter": "initial.k", "values": [1], "executor": "mpi"}, "executor"),
    ({"parameter": "initial.k", "values": [1], "bogus": 2}, r"unknown key 'bogus' in \[sweep\]"),
])
def test_bad_sweeps(sweep, match):
    scene = load_scene("fig4")
    scene["sweep"] = sweep
    with pytest.raises(ValueError, match=match):
        load_scene(scene)
