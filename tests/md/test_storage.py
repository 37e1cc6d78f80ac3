"""Initial states with imposed modes, the H5MD run file, checkpoints and bit-for-bit restart."""

import h5py
import numpy as np
import pytest

from confgas.md import EDMD, ImposedMode, random_state
from confgas.md.observables import sample
from confgas.md.scene import run_scene
from confgas.md.storage import read_checkpoint, write_checkpoint


def test_random_state_is_reproducible_and_thermal():
    a, b = random_state(300, 0.05, 2.0, seed=7), random_state(300, 0.05, 2.0, seed=7)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    assert not np.array_equal(a[0], random_state(300, 0.05, 2.0, seed=8)[0])
    obs = sample(a[0], a[1], a[2])
    assert obs["temperature"] == pytest.approx(2.0, rel=1e-12)
    np.testing.assert_allclose(obs["momentum"], 0.0, atol=1e-12)
    assert abs(obs["a2"]) < 4 * np.sqrt(20 / (4 * 300))  # Gaussian: std of the a2 estimate sqrt(5/N)


@pytest.mark.parametrize("field, direction, observable, sign", [
    ("rho", "x", "n_kx", 1), ("w_par", "x", "ux_kx", 1), ("w_perp", "y", "ux_ky", -1),
    ("w_perp", "x", "uy_kx", 1), ("theta", "y", "theta_ky", 1),
])
def test_imposed_mode_shows_in_its_observable(field, direction, observable, sign):
    """A mode A cos(k.r) gives a cos-component ~ N A / 2 (velocity scaled by v0(0), T
    normalised; w_perp along z x k, i.e. -x for k along y); the thermal noise of the sum is
    ~ sqrt(N)/2, so 5 sigma is 5 sqrt(N)/2 ~ 158 ~ 0.26 N A/2 here (N A/2 = 600), within rel=0.25
    of the expected value to about 4.7 sigma."""
    n, amp = 4000, 0.3
    mode = ImposedMode(field, amp, direction)
    obs = sample(*random_state(n, 0.05, 1.0, seed=1, mode=mode))["modes"]
    assert sign * obs[observable][0] == pytest.approx(n * amp / 2, rel=0.25)
    assert abs(obs[observable][1]) < 0.25 * n * amp / 2
    other = "n_ky" if observable != "n_ky" else "n_kx"
    assert abs(obs[other][0]) < 0.25 * n * amp / 2


def test_restart_from_checkpoint_is_bit_for_bit(tmp_path):
    sim = EDMD.random(300, 0.05, 1.0, seed=4, alpha=0.7, delta=1e-3, sync_every=700)
    sim.run(1000)
    write_checkpoint(tmp_path / "c.h5", sim, samples=3)
    sim.run(2500, record_events=True)
    restarted, counters = read_checkpoint(tmp_path / "c.h5")
    assert counters == {"samples": 3} and restarted.collisions == 1000
    restarted.run(2500)
    np.testing.assert_array_equal(restarted.positions, sim.positions)
    np.testing.assert_array_equal(restarted.velocities, sim.velocities)
    assert restarted.time == sim.time and restarted.collisions == sim.collisions


def test_state_of_another_row_layout_is_refused():
    """A checkpoint whose integer rows have another number of columns (the layout before the
    singly linked cells had 16) would index the wrong fields: from_state refuses it."""
    state = EDMD.random(50, 0.05, 1.0, seed=1).get_state()
    EDMD.from_state(state)
    state["k"] = np.zeros((50, 16), np.int32)
    with pytest.raises(ValueError, match="older event-loop layout"):
        EDMD.from_state(state)


def test_chunked_runs_follow_one_trajectory():
    """Splitting run() into pieces (as sampling does) does not change the trajectory."""
    a = EDMD.random(200, 0.05, 1.0, seed=2, alpha=0.8, delta=0.01, sync_every=333)
    b = EDMD.random(200, 0.05, 1.0, seed=2, alpha=0.8, delta=0.01, sync_every=333)
    a.run(2000)
    for _ in range(20):
        b.run(100)
    np.testing.assert_array_equal(a.positions, b.positions)
    assert a.time == b.time


SCENE = {"md": {"N": 200, "density": 0.05, "alpha": 0.7, "delta_star0": 1e-3, "seed": 3, "tau_max": 20,
                "sample_every": 1, "snapshots": [5.0], "checkpoint_every": 5, "plots": ["fig5", "fig7", "temperature"]}}


def test_scene_writes_h5md(tmp_path):
    path = run_scene(SCENE, tmp_path, progress=False)
    assert path == tmp_path / "md.h5" and not (tmp_path / "md.h5.part").exists()
    with h5py.File(path) as h5:
        assert list(h5["h5md"].attrs["version"]) == [1, 1]
        assert h5["h5md/creator"].attrs["name"] == b"confgas.md"   # fixed-length: read as bytes
        assert list(h5["particles/all/box/edges"]) == [pytest.approx(np.sqrt(200 / 0.05))] * 2
        np.testing.assert_allclose(h5["observables/collisions_per_particle/value"], np.arange(21.0))
        np.testing.assert_array_equal(h5["observables/temperature/step"], np.arange(21) * 100)
        assert h5["observables/modes/ux_ky/value"].shape == (21, 2)
        assert h5["particles/all/position/value"].shape == (1, 200, 2)
        assert h5["particles/all/position/step"][0] == 500
        assert h5["parameters"].attrs["alpha"] == 0.7
    for name in ("fig5", "fig7", "temperature"):
        assert (tmp_path / f"{name}.png").stat().st_size > 1000


def test_interrupted_scene_restarts_bit_for_bit(tmp_path, monkeypatch):
    reference = run_scene(SCENE, tmp_path / "ref", progress=False)
    calls = {"n": 0}
    original = EDMD.run

    def crash_after_13_calls(self, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] > 13:
            raise KeyboardInterrupt
        return original(self, *args, **kwargs)

    monkeypatch.setattr(EDMD, "run", crash_after_13_calls)
    with pytest.raises(KeyboardInterrupt):
        run_scene(SCENE, tmp_path / "cut", progress=False)
    with h5py.File(tmp_path / "cut" / "md.h5.part") as h5:  # nothing sampled is lost
        assert len(h5["observables/temperature/value"]) == 13
    calls["n"] = -100
    path = run_scene(SCENE, tmp_path / "cut", restart=True, progress=False)
    assert calls["n"] == -100 + 10  # resumed at the tau = 10 checkpoint: samples 11..20 only
    with h5py.File(reference) as ref, h5py.File(path) as new:
        def compare(name, obj):
            if isinstance(obj, h5py.Dataset) and not name.startswith("parameters"):
                np.testing.assert_array_equal(new[name][()], obj[()], err_msg=name)
        ref.visititems(compare)


def test_cli_runs_a_packaged_scene_with_overrides(tmp_path):
    import subprocess
    import sys

    out = subprocess.run(
        [sys.executable, "-m", "confgas.md", "fig5", "--set", "N=100", "--set", "tau_max=4", "--set", "snapshots=[]",
         "--out", str(tmp_path), "--quiet"],
        capture_output=True, text=True, check=True,
    )
    assert out.stdout.strip() == str(tmp_path / "md.h5")
    with h5py.File(tmp_path / "md.h5") as h5:
        assert h5["parameters"].attrs["N"] == 100
        assert h5["observables/collisions_per_particle/value"][-1] == 4.0
    assert (tmp_path / "fig5.png").exists() and (tmp_path / "temperature.png").exists()


def test_cli_scene_without_md_table(tmp_path):
    """Keys at the top level of the file (no [md] table) are used, and overridden there."""
    from confgas.md.__main__ import main

    scene = tmp_path / "flat.toml"
    scene.write_text("N = 60\ndensity = 0.05\nalpha = 0.9\ntau_max = 2\nsample_every = 1\n")
    main([str(scene), "--set", "N=50", "--out", str(tmp_path / "out"), "--quiet"])
    with h5py.File(tmp_path / "out" / "md.h5") as h5:
        assert h5["parameters"].attrs["N"] == 50 and h5["parameters"].attrs["alpha"] == 0.9
        assert h5["observables/collisions_per_particle/value"][-1] == 2.0


SMALL = {"md": {"N": 100, "density": 0.05, "alpha": 0.8, "delta_star0": 1e-3, "seed": 5, "tau_max": 10,
                "sample_every": 1, "checkpoint_every": 4}}


def _interrupted(outdir, monkeypatch, scene=SMALL, runs=6):
    """Run ``scene`` into ``outdir`` and crash it after ``runs`` calls of EDMD.run (past tau 4)."""
    original, calls = EDMD.run, {"n": 0}

    def crash(self, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] > runs:
            raise KeyboardInterrupt
        return original(self, *args, **kwargs)

    with monkeypatch.context() as m:
        m.setattr(EDMD, "run", crash)
        with pytest.raises(KeyboardInterrupt):
            run_scene(scene, outdir, progress=False)
    assert (outdir / "md_checkpoint.h5").exists() and (outdir / "md.h5.part").exists()


@pytest.mark.parametrize("change, match", [
    ({"alpha": 0.9}, r"differs .* in \['alpha'\]"),
    ({"seed": 6, "sample_every": 2}, r"in \['sample_every', 'seed'\]"),
    ({"tau_max": 3}, r"tau_max = 3 is below the checkpoint's tau = 4"),
])
def test_restart_refuses_another_scene(tmp_path, monkeypatch, change, match):
    _interrupted(tmp_path, monkeypatch)
    with pytest.raises(ValueError, match=match):
        run_scene({"md": {**SMALL["md"], **change}}, tmp_path, restart=True, progress=False)


def test_restart_may_extend_tau_max(tmp_path, monkeypatch):
    longer = {"md": {**SMALL["md"], "tau_max": 13}}
    reference = run_scene(longer, tmp_path / "ref", progress=False)
    _interrupted(tmp_path / "cut", monkeypatch)
    path = run_scene(longer, tmp_path / "cut", restart=True, progress=False)
    with h5py.File(reference) as ref, h5py.File(path) as new:
        assert new["parameters"].attrs["tau_max"] == 13
        for name in ("temperature", "a2", "collisions_per_particle"):
            np.testing.assert_array_equal(new[f"observables/{name}/value"][()], ref[f"observables/{name}/value"][()])


def test_restart_refuses_a_checkpoint_without_scene(tmp_path, monkeypatch):
    _interrupted(tmp_path, monkeypatch)
    sim, counters = read_checkpoint(tmp_path / "md_checkpoint.h5")
    write_checkpoint(tmp_path / "md_checkpoint.h5", sim, **counters)   # as written before scenes were stored
    with pytest.raises(ValueError, match="records no scene"):
        run_scene(SMALL, tmp_path, restart=True, progress=False)


def test_checkpoint_every_zero_writes_no_checkpoint(tmp_path):
    from confgas.md.scene import run_scene

    run_scene({"md": dict(N=50, density=0.05, alpha=0.9, delta_star0=0.1, tau_max=4, sample_every=1,
                          checkpoint_every=0)}, tmp_path, progress=False)
    assert (tmp_path / "md.h5").exists() and not (tmp_path / "md_checkpoint.h5").exists()


def test_restart_refuses_a_finished_run_and_an_empty_folder(tmp_path):
    """The library, not only the CLI: restart=True on a finished run (which it would start over
    before) or on a folder without an interrupted run is a ValueError, and the run file stays."""
    path = run_scene(SMALL, tmp_path / "done", progress=False)
    before = path.stat().st_mtime_ns
    with pytest.raises(ValueError, match="is a finished run"):
        run_scene(SMALL, tmp_path / "done", restart=True, progress=False)
    assert path.stat().st_mtime_ns == before
    with pytest.raises(ValueError, match="no interrupted run"):
        run_scene(SMALL, tmp_path / "empty", restart=True, progress=False)
