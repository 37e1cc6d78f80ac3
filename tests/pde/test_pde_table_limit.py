"""A run never ends on the transport table's limit without saying what it reached, the limit,
what physics lies beyond, whether a hydrodynamic cell can get that cold, and what to do."""

import numpy as np
import pytest

from confgas.errors import UnphysicalStateError
from confgas.pde import ConfinedGasPDE, initial, make_grid

GRID = make_grid([10.0, 10.0], (8, 8))


def one_cold_cell(t_cell, n_cell=1.0):
    """State at rest, N = T~ = 1 except N = ``n_cell``, T~ = ``t_cell`` in cell (4, 4)."""
    rho, theta = np.zeros(GRID.shape), np.zeros(GRID.shape)
    rho[4, 4], theta[4, 4] = n_cell - 1, t_cell - 1
    return initial.from_primitives(GRID, rho, 0, 0, theta).data


@pytest.mark.parametrize("n_cell, verdict", [(1.0, "numerical undershoot"), (0.004, "may really be this cold")])
def test_accepted_state_names_local_delta_limit_and_physics(n_cell, verdict):
    """Local Delta* = 0.15/sqrt(0.005) = 2.121 > 2.  Reachable from the densest cell (N = 1) by
    cooling (to Delta*_st = 0.078 < Delta*_H = 0.15) and expansion (T ~ n): 0.15 sqrt(1/N), i.e.
    0.15 at N = 1 (so the cold cell is numerical) and 2.37 at N = 0.004 (a near vacuum: physical)."""
    pde = ConfinedGasPDE(0.9, 0.15, scheme="fd")
    with pytest.raises(UnphysicalStateError) as err:
        pde.check(one_cold_cell(0.005, n_cell), 0.0, GRID)
    text = str(err.value)
    assert "local Delta* = 2.121" in text and f"T/T_H = 0.005, n/n_H = {n_cell:.3g} in" in text
    assert "cell (4, 4)" in text
    assert "limit 2 (d_far = 2)" in text and "no hydrodynamics" in text
    assert "d < 4.24" in text   # heating_tail.limits(0.9).d_antidamped = 4.2403
    assert f"Delta* <= {0.15 / np.sqrt(n_cell):.3g}" in text and verdict in text
    assert ("'weno'" in text) == (n_cell == 1.0)


def test_stage_failure_names_the_stage_and_the_last_accepted_state():
    pde = ConfinedGasPDE(0.9, 0.15, scheme="fd")
    pde.check(one_cold_cell(0.5), 0.0, GRID)            # accepted
    out = pde.make_rhs(GRID)(one_cold_cell(0.005), 0.0)  # a trial stage with local Delta* = 2.121
    assert np.all(np.isnan(out))
    text = str(pde.stage_failure("a test"))
    assert "in a time-step stage (a test): local Delta* = 2.121" in text and "limit 2" in text
    assert "numerical undershoot" in text and "'weno'" in text
    assert "The last accepted step (s = 0) had T/T_H >= 0.5" in text


def test_a_failed_ssp_stage_gets_the_same_diagnosis():
    """The SSP solvers' stage failures go through :meth:`ConfinedGasPDE.stage_error` as the other solvers' do:
    a stage leaving the table names the local Delta* and the verdict, not only the cause."""
    from confgas.pde import equations as eq

    pde = ConfinedGasPDE(0.9, 0.15, scheme="weno")
    u = one_cold_cell(0.005)
    where = 4 * 8 + 4
    err = pde.stage_error(eq.OUT_OF_TABLE, where, 0.0, GRID, pde.coldest_cell(u, where, 0.15))
    text = str(err)
    assert "local Delta* = 2.121" in text and "numerical undershoot" in text and "in a time-step stage" in text
