"""A homogeneous run reproduces the theory's homogeneous evolution T_H(s) (docs/theory.md#homogeneous-state)."""

import h5py
import numpy as np

from confgas.pde import ConfinedGasPDE, initial, make_grid
from confgas.pde.run import run
from confgas.theory import homogeneous


def test_homogeneous_run_reproduces_theory(tmp_path):
    """alpha = 0.75 from Delta*(0) = 1e-3: T_H falls ~30-fold by s = 20.  The reference is RK4
    (step 5e-3) on the table's coefficients, the theory integrates the normal-solution ODEs
    (rtol 1e-10): they agree to 1e-8 relative.  The fields stay exactly homogeneous (the state
    (1, 0, 1/2) is a fixed point of the scaled equations), to round-off."""
    s = np.linspace(0, 20, 21)
    pde = ConfinedGasPDE(0.75, 1e-3)
    grid = make_grid([10.0, 10.0], (8, 8))
    path, final, _ = run(pde, initial.from_primitives(grid, 0, 0, 0, 0), s[-1], tmp_path / "h.h5",
                         progress=False, sample_interval=1.0)
    with h5py.File(path) as h5:
        t, ref = h5["pde/reference/time"][()], h5["pde/reference/value"][()]
        totals = h5["pde/totals/value"][()]
    theory = homogeneous(alpha=0.75, delta_star0=1e-3, s=t)
    assert np.allclose(t, s)
    assert np.abs(ref[:, 1] / theory.T_ratio - 1).max() < 1e-8
    assert np.abs(ref[:, 0] / theory.delta_star - 1).max() < 1e-8
    assert theory.T_ratio[-1] < 0.05   # the test covers a large temperature drop
    assert np.abs(final.data - np.array([1, 0, 0, 0.5])[:, None, None]).max() < 1e-14
    assert np.abs(totals[:, [0, 3]] / totals[0, [0, 3]] - 1).max() < 1e-14 and not totals[:, 1:3].any()
