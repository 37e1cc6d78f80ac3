"""Guards: unphysical states stop the run with time, place and cause; samples stay on disk."""

import h5py
import numpy as np
import pytest

from confgas.errors import UnphysicalStateError
from confgas.pde import ConfinedGasPDE, initial, make_grid
from confgas.pde.run import run


@pytest.fixture(scope="module")
def pde():
    return ConfinedGasPDE(0.9, 1e-3, scheme="fd")


@pytest.mark.parametrize("field, value, cause", [
    (0, -0.1, "density"), (3, -0.1, "temperature"), (1, np.nan, "non-finite"), (3, np.inf, "non-finite")])
def test_check_names_cause_time_and_cell(pde, field, value, cause):
    grid = make_grid([10.0, 10.0], (8, 8))
    u = initial.from_primitives(grid, 0, 0, 0, 0).data.copy()
    u[field, 3, 5] = value
    with pytest.raises(UnphysicalStateError, match=cause) as err:
        pde.check(u, 2.5, grid)
    assert err.value.time == 2.5
    assert "cell (3, 5)" in err.value.where


def test_check_local_delta_star_outside_table():
    pde = ConfinedGasPDE(0.9, 1.5)
    grid = make_grid([10.0, 10.0], (8, 8))
    theta = np.zeros(grid.shape)
    theta[2, 1] = -0.6                        # local Delta* = 1.5/sqrt(0.4) = 2.37 > 2
    u = initial.from_primitives(grid, 0, 0, 0, theta).data
    with pytest.raises(UnphysicalStateError, match="outside the transport table") as err:
        pde.check(u, 0.0, grid)
    assert "cell (2, 1)" in err.value.where


def test_run_stops_midway_and_keeps_samples(tmp_path):
    """A supersonic velocity wave (w_par = 2, k = 0.2) steepens into a shock and rarefies the gas
    behind it until T/T_H collapses and the local Delta* leaves the table (measured: s = 2.86
    for FD 16^2, RK45); py-pde's controller then fails on NaN stages, which the run reports."""
    pde = ConfinedGasPDE(0.9, 1e-3, scheme="fd")
    grid = make_grid([2 * np.pi / 0.2] * 2, (16, 16))
    state = initial.with_modes(grid, [dict(k=0.2, w_par=2.0)])
    with pytest.raises(UnphysicalStateError, match="transport table") as err:
        run(pde, state, 50.0, tmp_path / "g.h5", solver="runge-kutta", progress=False, sample_interval=0.1)
    assert err.value.time > 0.5 and "cell (" in err.value.where
    assert not (tmp_path / "g.h5").exists()
    with h5py.File(tmp_path / "g.h5.part") as h5:
        assert h5["pde"].attrs["status"] == "failed"
        assert "transport table" in h5["pde"].attrs["error"]
        times = h5["pde/modes/time"][()]
    assert len(times) >= 5 and times[-1] <= err.value.time


def test_spectral_run_rejects_modes_outside_the_dealiased_band(tmp_path):
    """8x8 cells, box 2 pi/0.2: 2/3 dealiasing keeps |k_a| <= 0.4, so a mode or tracked
    wavevector at k = 0.6 (below Nyquist 0.8) would be zeroed; the run says so instead."""
    from confgas.pde.run import run_scene
    pde_cfg = dict(t_end=1.0, k0=0.2, grid=[8, 8], progress=False, modes=[dict(k=[0.6, 0.0], rho=1e-3)])
    scene = dict(alpha=0.9, delta_star0=1e-3, pde=pde_cfg)
    with pytest.raises(ValueError, match=r"mode k = \(0\.6, 0\).*\|k_x\| <= 0\.4, \|k_y\| <= 0\.4"):
        run_scene(scene, tmp_path)
    with pytest.raises(ValueError, match=r"mode k = \(0, -0\.6\)"):
        run_scene(dict(scene, pde=dict(pde_cfg, modes=[dict(k=[0.0, -0.6], rho=1e-3)])), tmp_path)
    with pytest.raises(ValueError, match=r"tracked wavevector k = \(0\.6, 0\.2\)"):
        run_scene(dict(scene, pde=dict(pde_cfg, modes=[dict(k=0.2, rho=1e-3)], track=[[0.6, 0.2]])), tmp_path)
    assert not (tmp_path / "pde.h5.part").exists()
    grid = make_grid([2 * np.pi / 0.2] * 2, (8, 8))
    state = initial.with_modes(grid, [dict(k=0.6, rho=1e-3)])
    with pytest.raises(ValueError, match="tracked wavevector"):
        run(ConfinedGasPDE(0.9, 1e-3), state, 1.0, tmp_path / "s.h5", track=[[0.6, 0]], progress=False)
    # the finite-volume schemes evolve every mode below Nyquist
    path, _, _ = run(ConfinedGasPDE(0.9, 1e-3, scheme="fd"), state, 1.0, tmp_path / "f.h5", track=[[0.6, 0]],
                     progress=False)
    with h5py.File(path) as h5:
        assert abs(h5["pde/modes/value"][0, 0, 0] - 1e-3) < 1e-12


@pytest.mark.parametrize("exc", [RuntimeError("the step size control gave up"),
                                 UnphysicalStateError("density <= 0", time=1.0)])
def test_run_reraises_solver_errors_unchained(tmp_path, monkeypatch, exc):
    """An error ``run`` re-raises unchanged is not chained to itself (``raise err from err``)."""
    pde = ConfinedGasPDE(0.9, 1e-3, scheme="fd")

    def fail(*args, **kwargs):
        raise exc

    monkeypatch.setattr(pde, "solve", fail)
    grid = make_grid([10.0, 10.0], (8, 8))
    with pytest.raises(type(exc)) as err:
        run(pde, initial.from_primitives(grid, 0, 0, 0, 0), 1.0, tmp_path / "r.h5", progress=False)
    assert err.value is exc and err.value.__cause__ is None
    with h5py.File(tmp_path / "r.h5.part") as h5:
        assert h5["pde"].attrs["status"] == "failed"


def test_cli_reports_a_runtime_error_in_one_line(tmp_path, monkeypatch, capsys):
    import confgas.pde.__main__ as cli
    import confgas.pde.run

    def fail(scene, outdir, restart=False):
        raise RuntimeError("the step size control\ngave up")

    monkeypatch.setattr(confgas.pde.run, "run_scene", fail)
    assert cli.main(["--out", str(tmp_path), "--set", "t_end=1"]) == 2
    assert capsys.readouterr().err == "python -m confgas.pde: error: the step size control gave up\n"
