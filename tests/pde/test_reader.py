"""``confgas.pde.open_run``: a real run read into xarray, checked against the scene that made it."""

import json
import math
import sys

import h5py
import numpy as np
import pde
import pytest

from confgas.pde import open_run

xr = pytest.importorskip("xarray")


def test_open_run_gives_modes_reference_totals_and_snapshots(short_run, short_scene):
    cfg = short_scene["pde"]
    lx, ly = cfg["box"]
    run = open_run(short_run)          # the folder; the file path gives the same
    xr.testing.assert_identical(run.modes, open_run(short_run / "pde.h5").modes)
    modes = run.modes
    assert modes.dims == ("time", "wavevector", "field") and modes.dtype == complex
    assert list(modes.field.values) == ["rho", "w_par", "w_perp", "theta"]
    np.testing.assert_allclose(modes.time, 0.25 * np.arange(9), rtol=0, atol=1e-12)
    np.testing.assert_allclose(modes.kx, [2 * math.pi / lx, 0.0])
    np.testing.assert_allclose(modes.ky, [0.0, 2 * math.pi / ly])
    # s = 0: the scene's amplitudes (round-off of the conservative round trip and of the projection)
    start = modes.isel(time=0)
    assert abs(start.sel(field="rho")[0] - 1e-3) < 1e-15 and abs(start.sel(field="w_par")[0] - 1e-3j) < 1e-15
    assert abs(start.sel(field="theta")[1] + 1e-3) < 1e-15
    # the reference starts at (Delta*(0), 1); N = integral of n/n_H = |box| at all s (mass is
    # conserved to round-off: 1e-12 relative)
    np.testing.assert_allclose(run.reference.isel(time=0), [1e-3, 1.0], rtol=1e-15)
    np.testing.assert_allclose(run.totals.sel(quantity="N"), lx * ly, rtol=1e-12)
    assert list(run.totals.quantity.values) == ["N", "M_x", "M_y", "E"]
    # units and the scene as attributes
    assert "l = 1/(n_H sigma)" in modes.attrs["units"] and "collisions" in modes.time.attrs["units"]
    assert json.loads(modes.attrs["scene"])["pde"]["modes"] == cfg["modes"]
    assert modes.attrs["status"] == "complete" and modes.attrs["alpha"] == 0.9


def test_snapshots_dataset_over_time_x_y(short_run, short_scene):
    cfg = short_scene["pde"]
    (lx, ly), (nx, ny) = cfg["box"], cfg["grid"]
    snaps = open_run(short_run).snapshots
    assert set(snaps.data_vars) == {"rho", "w_x", "w_y", "theta"} and snaps.rho.dims == ("time", "x", "y")
    np.testing.assert_allclose(snaps.x, (np.arange(nx) + 0.5) * lx / nx, rtol=1e-15)
    np.testing.assert_allclose(snaps.y, (np.arange(ny) + 0.5) * ly / ny, rtol=1e-15)
    np.testing.assert_allclose(snaps.time, 0.5 * np.arange(5), rtol=0, atol=1e-12)
    # s = 0 on the named coordinates: rho = 1e-3 cos(k x), theta = -1e-3 cos(q y); round-off only
    first = snaps.isel(time=0, drop=True)
    want_rho = 1e-3 * np.cos(2 * math.pi / lx * snaps.x) + 0 * snaps.y
    xr.testing.assert_allclose(first.rho, want_rho.transpose("x", "y"), rtol=0, atol=1e-15)
    xr.testing.assert_allclose(first.theta, (-1e-3 * np.cos(2 * math.pi / ly * snaps.y) + 0 * snaps.x)
                               .transpose("x", "y"), rtol=0, atol=1e-15)
    # the same numbers as py-pde's own reader (w = the vector field, components x, y)
    stored = pde.FileStorage(short_run / "pde_fields.h5")[-1]
    np.testing.assert_array_equal(snaps.w_y.isel(time=-1), stored[1].data[1])
    assert "collisions" in snaps.time.attrs["units"] and "n/n_H" in snaps.attrs["fields"]


def test_open_run_reads_a_failed_run(failed_run):
    path, err = failed_run
    run = open_run(path.with_name(path.name + ".part"))
    assert run.modes.attrs["status"] == "failed" and "transport table" in run.modes.attrs["error"]
    assert run.snapshots.time[-1] <= err.time and len(run.snapshots.time) >= 5


def test_open_run_bad_input(tmp_path, short_run, monkeypatch):
    with h5py.File(tmp_path / "other.h5", "w") as h5:
        h5["x"] = 1
    with pytest.raises(ValueError, match="not a PDE run file"):
        open_run(tmp_path / "other.h5")
    with pytest.raises(FileNotFoundError):
        open_run(tmp_path / "missing.h5")
    monkeypatch.setitem(sys.modules, "xarray", None)     # as if xarray were not installed
    with pytest.raises(ImportError, match=r"confgas\[xarray\]"):
        open_run(short_run)


def test_open_run_missing_snapshot_file(tmp_path, short_run):
    for name in ("pde.h5", "pde_fields.h5"):
        (tmp_path / name).write_bytes((short_run / name).read_bytes())
    (tmp_path / "pde_fields.h5").unlink()
    with pytest.raises(FileNotFoundError, match="snapshot file"):
        open_run(tmp_path)
