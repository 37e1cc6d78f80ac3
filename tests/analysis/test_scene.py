"""Scene loading, validation and the theory components of the runner."""

import json
import subprocess
import sys

import h5py
import numpy as np
import pytest

from confgas.analysis import load_scene, packaged_scenes, run_scene
from confgas.theory import TransportTable, linear_modes


def test_packaged_figure_scenes_exist():
    assert {"fig1", "fig2", "fig3", "fig4"} <= set(packaged_scenes())


def test_fig4_scene_writes_data_and_figure(tmp_path):
    out = run_scene("fig4", tmp_path / "fig4")
    assert (out / "fig4_linear.png").stat().st_size > 10_000
    with h5py.File(out / "run.h5") as h5:
        scene = json.loads(h5["parameters"].attrs["scene"])
        assert scene["model"]["alpha"] == 0.9
        assert set(json.loads(h5["parameters"].attrs["skipped"])) >= {"md", "pde"}
        assert "numpy" in h5["parameters/versions"].attrs
        s, w = h5["theory/linear/s"][()], h5["theory/linear/w_perp"][()]
    # the stored curve is the library's linear solution for the scene's initial data
    ref = linear_modes(0.9, 1e-3, 0.2, s[::100], rho=1e-3, w_par=1e-3, w_perp=1e-4, theta=-1e-3)
    np.testing.assert_allclose(w[::100], ref.w_perp, rtol=1e-8)


def test_model_density_runs_the_theory_and_the_pde_with_enskog(tmp_path):
    """``[model] density`` reaches the theory components and the PDE: the stored linear curve is the library's
    Enskog solution (1e-8), the PDE run carries the density and its k = 0.2 mode follows the same Enskog linear
    theory (amplitudes 0.1 x the seed's: nonlinear part ~1e-6, spectral 16^2 exact for one mode; tolerance 1e-4
    of the peak), not the dilute one; a dilute-only scheme (fd) is refused up front."""
    amps = dict(rho=1e-4, w_par=1e-4, w_perp=1e-5, theta=-1e-4)
    scene = load_scene("fig4")
    scene["model"]["density"] = 0.2
    scene["initial"].update(amps)
    scene["linear"].update(s_max=20.0, samples=11)
    scene["pde"] = {"t_end": 20.0, "grid": [16, 16], "modes": [{"k": [0.2, 0.0], **amps}], "tolerance": 1e-12,
                    "sample_interval": 2.0, "progress": False}
    out = run_scene(scene, tmp_path)
    with h5py.File(out / "run.h5") as h5:
        assert h5["theory/linear"].attrs["density"] == 0.2
        s, w = h5["theory/linear/s"][()], h5["theory/linear/w_perp"][()]
    with h5py.File(out / "pde.h5") as h5:
        assert h5["pde"].attrs["density"] == 0.2
        t, modes = h5["pde/modes/time"][()], h5["pde/modes/value"][()]
    table = TransportTable(0.9, density=0.2)
    np.testing.assert_allclose(w, linear_modes(0.9, 1e-3, 0.2, s, **amps, table=table).w_perp, rtol=1e-8)
    ref, dilute = (linear_modes(0.9, 1e-3, 0.2, t, **amps, table=tab).w_perp for tab in (table, None))
    got = modes[:, 0, 2]   # w_perp of the tracked mode
    assert np.abs(got - ref).max() < 1e-4 * np.abs(ref).max()
    assert np.abs(got - dilute).max() > 1e-2 * np.abs(ref).max()   # the density does enter
    scene["pde"]["scheme"] = "fd"
    with pytest.raises(ValueError, match="scheme 'fd' is dilute only"):
        load_scene(scene)


def test_w_par_reading_W(tmp_path):
    base = load_scene("fig4")
    base["initial"]["w_par_reading"] = "W"
    base["linear"].update(s_max=10.0, samples=11)
    out = run_scene(base, tmp_path)
    with h5py.File(out / "run.h5") as h5:
        w0 = h5["theory/linear/w_par"][0]
    assert w0 == pytest.approx(-1e-3j)          # W = i w_par = 1e-3


def test_coefficient_scene(tmp_path):
    out = run_scene("fig1", tmp_path)
    with h5py.File(out / "run.h5") as h5:
        a2 = h5["theory/coefficients/a2"][()]
        assert h5["theory/coefficients"].attrs["delta_star_st"] == pytest.approx(0.1537090, abs=1e-7)
    assert a2.min() == pytest.approx(-0.06548, abs=1e-4)


@pytest.mark.parametrize("patch, match", [
    ({"bogus": 1}, "unknown key 'bogus' in the scene"),
    ({"linear": {"smax": 3}}, r"unknown key 'smax' in \[linear\]; did you mean 's_max'\?"),
    ({"model": {"alpha": 1.5}}, "alpha"),
    ({"initial": {"delta_star0": -1.0, "k": 0.2}}, "delta_star0"),
    ({"initial": {"delta_star0": 1e-3, "k": -0.2}}, "initial.k"),
    ({"linear": {"samples": 1}}, "linear.samples"),
])
def test_bad_scenes(patch, match):
    scene = load_scene("fig4")
    for key, value in patch.items():
        scene[key] = {**scene.get(key, {}), **value} if isinstance(value, dict) and key != "bogus" else value
    with pytest.raises(ValueError, match=match):
        load_scene(scene)


def test_unknown_scene_name():
    with pytest.raises(ValueError, match="packaged"):
        load_scene("no-such-scene")


def test_theory_scene_imports_no_md_or_pde(tmp_path):
    code = ("import sys; from confgas.analysis import run_scene; run_scene('fig2', sys.argv[1]); "
            "print(sorted(m for m in sys.modules if m.startswith(('confgas.md', 'confgas.pde'))))")
    res = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True, text=True, check=True)
    assert res.stdout.strip() == "[]"


def test_cli(tmp_path):
    res = subprocess.run([sys.executable, "-m", "confgas", "run", "fig2", "--out", str(tmp_path)],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "fig2_coefficients.png").exists()
    bad = subprocess.run([sys.executable, "-m", "confgas", "run", "nope"], capture_output=True, text=True)
    assert bad.returncode == 2 and "packaged" in bad.stderr
