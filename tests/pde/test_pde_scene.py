"""Scene runner and CLI."""

import tomllib
from importlib import resources

import h5py
import numpy as np
import pytest

from confgas.pde.__main__ import main
from confgas.pde.run import run_scene

SCENE = dict(alpha=0.9, delta_star0=1e-3,
             pde=dict(t_end=3.0, grid=[16, 16], sample_interval=0.5, snapshot_every=2, progress=False,
                      modes=[dict(k=[0.2, 0.0], rho=1e-3, w_par=[1e-3, 0.0], w_perp=1e-4, theta=-1e-3)],
                      random=dict(amplitude=1e-4, k_max=0.5, seed=2)))


def test_run_scene_writes_file_and_plot(tmp_path):
    path = run_scene(SCENE, tmp_path)
    assert path == tmp_path / "pde.h5" and (tmp_path / "pde_modes.png").stat().st_size > 0
    with h5py.File(path) as h5:
        g = h5["pde"]
        assert g.attrs["status"] == "complete" and "collisions" in g.attrs["units"]
        assert g["modes/value"].shape == (7, 1, 4)
        assert g.attrs["snapshots"] == "pde_fields.h5"
        assert np.allclose(g["wavevectors"][()], [[0.2, 0.0]])
        assert "numpy" in h5["parameters/versions"].attrs
    with pytest.raises(ValueError, match="unknown PDE scene keys"):
        run_scene(dict(SCENE, pde=dict(SCENE["pde"], gird=[8, 8])), tmp_path)


def test_cli_runs_a_packaged_scene_with_overrides(tmp_path, capsys):
    scene = resources.files("confgas.pde") / "scenes" / "fig4.toml"
    assert "modes" in tomllib.loads(scene.read_text())["pde"]
    code = main([str(scene), "--out", str(tmp_path), "--set", "t_end=2.0", "--set", "grid=[8, 8]",
                 "--set", "progress=false"])
    assert code == 0 and (tmp_path / "pde.h5").exists()
    assert main(["--out", str(tmp_path), "--set", "alpha=1.5", "--set", "delta_star0=1e-3",
                 "--set", "t_end=1", "--set", "k0=0.2"]) == 2
    assert "alpha" in capsys.readouterr().err


def test_run_accepts_py_pde_storage(tmp_path):
    from pde import MemoryStorage

    from confgas.pde import ConfinedGasPDE, initial, make_grid
    from confgas.pde.run import run
    storage = MemoryStorage()
    grid = make_grid([10.0, 10.0], (8, 8))
    run(ConfinedGasPDE(0.9, 1e-3), initial.with_modes(grid, [dict(k=2 * np.pi / 10, rho=1e-3)]), 2.0,
        tmp_path / "r.h5", progress=False, trackers_extra=[storage.tracker(1.0)])
    assert np.allclose(storage.times, [0, 1, 2]) and storage[0].data.shape == (4, 8, 8)


def test_scene_config_reads_project_scene_tables():
    from confgas.pde.run import scene_config
    cfg = scene_config({"model": {"alpha": 0.8}, "initial": {"delta_star0": 0.1}, "pde": {"t_end": 1.0}})
    assert cfg == {"alpha": 0.8, "delta_star0": 0.1, "t_end": 1.0}
    with pytest.raises(ValueError, match="needs 'delta_star0'"):
        scene_config({"model": {"alpha": 0.8}, "pde": {"t_end": 1.0}})


def test_run_scene_from_field_arrays(tmp_path):
    """The path the analysis uses for coarse-grained MD: fields from an .npz file."""
    from confgas.pde import make_grid
    grid = make_grid([10.0, 10.0], (8, 8))
    x = np.moveaxis(grid.cell_coords, -1, 0)[0]
    np.savez(tmp_path / "f.npz", rho=0.01 * np.cos(2 * np.pi * x / 10), w_x=np.zeros((8, 8)),
             w_y=np.zeros((8, 8)), theta=np.zeros((8, 8)))
    path = run_scene(dict(alpha=0.9, delta_star0=1e-3, pde=dict(t_end=0.5, box=[10.0, 10.0], grid=[8, 8],
                                                                 fields=str(tmp_path / "f.npz"), progress=False)),
                     tmp_path)
    with h5py.File(path) as h5:
        assert abs(h5["pde/modes/value"][0, 0, 0] - 0.01) < 1e-15
        assert np.allclose(h5["pde/wavevectors"][()], [[2 * np.pi / 10, 0]])


def test_cli_scene_without_pde_table(tmp_path):
    """Keys at the top level of the scene file (no [pde] table): --set overrides them there."""
    from confgas.pde.__main__ import build_scene, parse_args
    scene = tmp_path / "flat.toml"
    scene.write_text("alpha = 0.9\ndelta_star0 = 1e-3\nt_end = 5.0\nk0 = 0.2\ngrid = [8, 8]\n"
                     "modes = [{k = 0.2, rho = 1e-3}]\n")
    built = build_scene(parse_args([str(scene), "--set", "t_end=1.0", "--set", "progress=false"]))
    assert "pde" not in built and built["t_end"] == 1.0 and built["progress"] is False
    assert main([str(scene), "--out", str(tmp_path), "--set", "t_end=1.0", "--set", "progress=false"]) == 0
    with h5py.File(tmp_path / "pde.h5") as h5:
        assert h5["pde/modes/time"][-1] == 1.0


@pytest.mark.parametrize("extra", [dict(modes=[dict(k=0.2, rho=1e-3)]), dict(random=dict(amplitude=1e-4, k_max=0.5))])
def test_run_scene_refuses_fields_with_modes_or_random(tmp_path, extra):
    np.savez(tmp_path / "f.npz", **{f: np.zeros((8, 8)) for f in ("rho", "w_x", "w_y", "theta")})
    cfg = dict(t_end=0.5, k0=0.2, grid=[8, 8], fields=str(tmp_path / "f.npz"), progress=False, **extra)
    with pytest.raises(ValueError, match=f"'fields' together with \\['{next(iter(extra))}'\\]"):
        run_scene(dict(alpha=0.9, delta_star0=1e-3, pde=cfg), tmp_path)
    assert not (tmp_path / "pde.h5").exists()


@pytest.mark.parametrize("scheme, default, refused", [("fv", "runge-kutta", "imex"), ("weno", "ssp-rk3", "imex"),
                                                      ("fv", "runge-kutta", "ssp-rk3")])
def test_scheme_is_selectable_in_a_scene(tmp_path, scheme, default, refused):
    """``scheme`` in a scene's ``[pde]`` table runs that scheme with its default solver (recorded
    in the file); a solver the scheme cannot take is refused, naming what to use instead."""
    scene = {"alpha": 0.9, "delta_star0": 1e-3,
             "pde": {"t_end": 1.0, "grid": [8, 8], "scheme": scheme, "progress": False,
                     "modes": [{"k": [0.2, 0.0], "rho": 1e-3}]}}
    with h5py.File(run_scene(scene, tmp_path)) as h5:
        attrs = h5["pde"].attrs
        assert attrs["scheme"] == scheme and attrs["solver"] == default and attrs["status"] == "complete"
    with pytest.raises(ValueError, match="runge-kutta" if refused == "imex" else "weno"):
        run_scene({**scene, "pde": {**scene["pde"], "solver": refused}}, tmp_path / "refused")
