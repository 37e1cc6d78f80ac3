"""H5MD conformance of a real MD run file, checked by an independent reader (pyh5md) and against the
H5MD 1.1 specification's required structure (https://www.nongnu.org/h5md/h5md.html), read with
low-level h5py so that nothing of confgas's own writer is reused."""

import h5py
import numpy as np
import pyh5md
import pytest

from confgas.md.scene import run_scene

SCENE = {"md": {"N": 64, "density": 0.05, "alpha": 0.8, "delta_star0": 1e-3, "seed": 2, "tau_max": 4,
                "sample_every": 1, "snapshots": [2.0, 4.0], "checkpoint_every": 0}}


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    return run_scene(SCENE, tmp_path_factory.mktemp("h5md"), progress=False)


def string_attr(obj, name):
    """The attribute ``name`` of ``obj`` as a string; fails unless it is a fixed-length string, as
    H5MD 1.1 requires of the author/creator name and version."""
    kind = obj.attrs.get_id(name).get_type()
    assert isinstance(kind, h5py.h5t.TypeStringID), f"{obj.name}@{name} is not a string"
    assert not kind.is_variable_str(), f"{obj.name}@{name} is a variable-length string"
    value = obj.attrs[name]
    return value.decode() if isinstance(value, bytes) else str(value)


def test_h5md_header_follows_the_specification(run_file):
    with h5py.File(run_file, "r") as h5:
        meta = h5["h5md"]
        assert meta.attrs["version"].tolist() == [1, 1]
        assert string_attr(meta["author"], "name") == "confgas"
        assert string_attr(meta["creator"], "name") == "confgas.md"
        assert string_attr(meta["creator"], "version")


def test_particles_and_observables_follow_the_specification(run_file):
    """particles/all: box (dimension, boundary of fixed-length strings, edges of length D) and
    time-dependent elements position, velocity {step (integer), time (float), value (n, N, D)};
    every observable a time-dependent element of the same length."""
    with h5py.File(run_file, "r") as h5:
        box = h5["particles/all/box"]
        assert int(box.attrs["dimension"]) == 2
        kind = box.attrs.get_id("boundary").get_type()
        assert isinstance(kind, h5py.h5t.TypeStringID) and not kind.is_variable_str()
        assert [b.decode() for b in box.attrs["boundary"]] == ["periodic", "periodic"]
        assert box["edges"].shape == (2,)
        for name in ("position", "velocity"):
            element = h5["particles/all"][name]
            assert element["step"].dtype.kind == "i" and element["time"].dtype.kind == "f"
            assert element["value"].shape == (len(element["step"]), 64, 2) == (2, 64, 2)
        n = len(h5["observables/temperature/step"])
        for name in ("temperature", "a2", "a3", "collisions_per_particle", "momentum", "modes/ux_ky"):
            element = h5["observables"][name]
            assert len(element["step"]) == len(element["time"]) == len(element["value"]) == n == 5


def test_pyh5md_reads_the_run_file(run_file):
    """The independent reader opens the file (it checks the h5md group) and reads its elements."""
    with pyh5md.File(str(run_file), "r") as f:
        particles = f.particles_group("all")
        position = pyh5md.element(particles, "position")
        assert position.element_type == "TimeElement"
        assert position.value.shape == (2, 64, 2)
        np.testing.assert_array_equal(position.step[()], [64, 128])     # tau = 2, 4: tau N / 2 collisions
        edges = pyh5md.element(particles["box"], "edges")
        assert edges.element_type == "FixedElement"
        assert np.all(position.value[()] >= 0) and np.all(position.value[()] <= edges[0])
        temperature = pyh5md.element(f["observables"], "temperature")
        assert temperature.element_type == "TimeElement" and temperature.value.shape == (5,)
        assert temperature.value[0] == pytest.approx(1.0)       # T0 = 1 exactly (the initial state is rescaled)
