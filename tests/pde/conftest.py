"""Fixtures of the PDE tests: short real runs whose output files the storage and reader tests read."""

import copy
import math

import pytest

from confgas.errors import UnphysicalStateError
from confgas.pde import ConfinedGasPDE, initial, make_grid
from confgas.pde.run import run, run_scene

# a non-square box and grid (x and y cannot be swapped unnoticed): rho along x, theta along y
SHORT_BOX, SHORT_GRID = (20.0, 10.0), (16, 8)
SHORT_MODES = [dict(k=[2 * math.pi / SHORT_BOX[0], 0.0], rho=1e-3, w_par=[0.0, 1e-3]),
               dict(k=[0.0, 2 * math.pi / SHORT_BOX[1]], theta=-1e-3)]
SHORT_SCENE = dict(alpha=0.9, delta_star0=1e-3,
                   pde=dict(t_end=2.0, box=list(SHORT_BOX), grid=list(SHORT_GRID), sample_interval=0.25,
                            snapshot_every=2, progress=False, modes=SHORT_MODES))


@pytest.fixture
def short_scene():
    """The scene of :func:`short_run` (a copy: tests may change it)."""
    return copy.deepcopy(SHORT_SCENE)


@pytest.fixture(scope="session")
def short_run(tmp_path_factory):
    """Folder of a complete spectral run: 9 samples (s = 0, 0.25, ..., 2), snapshots at every 2nd."""
    out = tmp_path_factory.mktemp("short_run")
    run_scene(SHORT_SCENE, out)
    return out


@pytest.fixture(scope="session")
def failed_run(tmp_path_factory):
    """(run file path, error) of a run that goes unphysical: a supersonic wave (w_par = 2, k = 0.2)
    steepens until the local Delta* leaves the table near s = 2.9 with RK45 (see test_pde_guards)."""
    out = tmp_path_factory.mktemp("failed_run")
    grid = make_grid([2 * math.pi / 0.2] * 2, (16, 16))
    state = initial.with_modes(grid, [dict(k=0.2, w_par=2.0)])
    with pytest.raises(UnphysicalStateError) as err:
        run(ConfinedGasPDE(0.9, 1e-3, scheme="fd"), state, 50.0, out / "g.h5", solver="runge-kutta",
            progress=False, sample_interval=0.1, snapshot_every=2)
    return out / "g.h5", err.value
