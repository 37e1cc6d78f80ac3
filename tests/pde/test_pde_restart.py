"""Checkpoints and restarts of PDE runs (confgas.pde.checkpoint): a killed run continues bit for bit,
a finished run or another scene is refused, and Ctrl-C keeps the run's partial file."""

import copy
import subprocess
import sys
import textwrap

import h5py
import numpy as np
import pytest

from confgas.pde import __main__ as pde_cli
from confgas.pde import checkpoint
from confgas.pde.run import run_scene

KILL_AFTER = """
import os, sys
from pathlib import Path
from confgas.pde import checkpoint
from confgas.pde.run import run_scene
calls = [0]
original = checkpoint.CheckpointTracker.handle
def handle(self, field, t):
    calls[0] += 1
    if calls[0] > {writes}:
        os._exit(9)  # killed after the sample, before its checkpoint: no Python cleanup
    return original(self, field, t)
checkpoint.CheckpointTracker.handle = handle
run_scene({scene}, Path(sys.argv[1]))
"""

NOISE = {"density": 0.05, "seed": 3, "k_max": 0.7}


def _same_files(reference, path):
    """Every dataset of the two runs' files (run and snapshots) equal, bit for bit."""
    for a, b in ((reference, path), (reference.with_name("pde_fields.h5"), path.with_name("pde_fields.h5"))):
        with h5py.File(a) as ref, h5py.File(b) as new:
            def compare(name, obj, ref=ref, new=new):
                if isinstance(obj, h5py.Dataset) and not name.startswith("parameters"):
                    np.testing.assert_array_equal(new[name][()], obj[()], err_msg=name)
            ref.visititems(compare)
    with h5py.File(reference) as ref, h5py.File(path) as new:
        assert new["pde"].attrs["steps"] == ref["pde"].attrs["steps"]
        assert new["pde"].attrs["status"] == "complete"


@pytest.mark.parametrize("variant", ["spectral", "weno-noise", "spectral-noise"])
def test_killed_run_continues_bit_for_bit(tmp_path, short_scene, variant):
    """Killed (os._exit) after 5 checkpoints, between the 6th sample and its checkpoint: the run file holds
    one sample more than the checkpoint; the restart cuts it back and ends with the files of the
    uninterrupted run, bit for bit (samples, snapshots, step count); for the weno scheme with noise
    the generator's state goes on too."""
    scene = copy.deepcopy(short_scene)
    if variant == "weno-noise":
        scene["pde"].update(scheme="weno", solver="ssp-rk3-rkl2", noise=NOISE, grid=[16, 16], box=[20.0, 20.0],
                            modes=[dict(k=[2 * np.pi / 20.0, 0.0], rho=1e-2)])
    if variant == "spectral-noise":   # the fluctuating solver: fixed steps (31 particles a cell)
        scene["pde"].update(solver="fluctuating", noise=NOISE)
    reference = run_scene(copy.deepcopy(scene), tmp_path / "ref")
    script = textwrap.dedent(KILL_AFTER.format(writes=5, scene=repr(scene)))
    done = subprocess.run([sys.executable, "-c", script, str(tmp_path / "cut")], capture_output=True, text=True)
    assert done.returncode == 9, done.stderr
    with h5py.File(tmp_path / "cut" / "pde.h5.part") as h5:
        assert len(h5["pde/modes/value"]) == 6
    assert checkpoint.read(tmp_path / "cut" / "pde_checkpoint.h5").samples == 5
    path = run_scene(copy.deepcopy(scene), tmp_path / "cut", restart=True)
    _same_files(reference, path)
    assert not (tmp_path / "cut" / "pde_checkpoint.h5").exists()   # a finished run keeps no checkpoint


def test_restart_is_refused_for_a_finished_run_a_missing_one_and_another_scene(tmp_path, short_scene):
    out = tmp_path / "run"
    with pytest.raises(ValueError, match="no interrupted run with a checkpoint"):
        run_scene(copy.deepcopy(short_scene), out, restart=True)
    run_scene(copy.deepcopy(short_scene), out)
    with pytest.raises(ValueError, match="is a finished run"):
        run_scene(copy.deepcopy(short_scene), out, restart=True)
    # the command line: one line on stderr and exit status 2
    argv = ["--set", "alpha=0.9", "--set", "delta_star0=1e-3", "--set", "t_end=1.0", "--set", "progress=false",
            "--out", str(out), "--restart"]
    assert pde_cli.main(argv) == 2
    # an interrupted run continued with another scene
    part = out / "pde.h5"
    part.rename(out / "pde.h5.part")
    checkpoint.write(out / "pde_checkpoint.h5", checkpoint.Checkpoint(
        np.zeros((4, 16, 8)), 1.0, 1.0, 0.1, 5, 3, 10, None, {"pde": {**short_scene["pde"], "alpha": 0.9}}))
    other = copy.deepcopy(short_scene)
    other["pde"]["grid"] = [32, 8]
    with pytest.raises(ValueError, match="the parameters differ"):
        run_scene(other, out, restart=True)


def test_ctrl_c_keeps_the_partial_run_file(tmp_path, short_scene, monkeypatch):
    """py-pde's controller returns normally on KeyboardInterrupt; the run must not then be renamed as
    complete: it raises KeyboardInterrupt, the .part file says "interrupted", and a restart finishes it."""
    original = checkpoint.CheckpointTracker.handle
    calls = [0]

    def handle(self, field, t):
        calls[0] += 1
        if calls[0] == 4:
            raise KeyboardInterrupt
        return original(self, field, t)

    monkeypatch.setattr(checkpoint.CheckpointTracker, "handle", handle)
    with pytest.raises(KeyboardInterrupt):
        run_scene(copy.deepcopy(short_scene), tmp_path / "run")
    with h5py.File(tmp_path / "run" / "pde.h5.part") as h5:
        assert h5["pde"].attrs["status"] == "interrupted"
    monkeypatch.setattr(checkpoint.CheckpointTracker, "handle", original)
    path = run_scene(copy.deepcopy(short_scene), tmp_path / "run", restart=True)
    with h5py.File(path) as h5:
        assert h5["pde"].attrs["status"] == "complete" and len(h5["pde/modes/value"]) == 9
