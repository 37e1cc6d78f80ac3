"""A run never ends on the transport table's limit without saying what it reached, the limit,
what physics lies beyond and what to do (issue 9 item 3)."""

import numpy as np
import pytest

from confgas.errors import UnphysicalStateError
from confgas.pde import ConfinedGasPDE, initial, make_grid


GRID = make_grid([10.0, 10.0], (8, 8))


def one_cold_cell(t_cell):
    """Conservative state at rest, uniform density, T~ = 1 except T~ = ``t_cell`` in cell (4, 4)."""
    theta = np.zeros(GRID.shape)
    theta[4, 4] = t_cell - 1
    return initial.from_primitives(GRID, 0, 0, 0, theta).data


def test_accepted_state_names_local_delta_limit_and_physics():
    pde = ConfinedGasPDE(0.9, 0.15, scheme="fd")
    with pytest.raises(UnphysicalStateError) as err:
        pde.check(one_cold_cell(0.005), 0.0, GRID)       # local Delta* = 0.15/sqrt(0.005) = 2.121 > 2
    text = str(err.value)
    assert "local Delta* = 2.121" in text and "T/T_H = 0.005, n/n_H = 1 in" in text and "cell (4, 4)" in text
    assert "limit 2 (its d_far = 2)" in text and "no hydrodynamics" in text
    assert "d < 4.24" in text   # heating_tail.limits(0.9).d_antidamped = 4.2403
    assert "only the MD describes" in text


@pytest.mark.parametrize("t_accepted, verdict", [(1.0, "undershoot of a trial stage"), (0.006, "already near")])
def test_stage_failure_says_whether_the_last_accepted_state_was_cold(t_accepted, verdict):
    """A trial stage with one cell at T~ = 0.005 (local Delta* = 2.121): after an accepted state
    with T~ >= 1 (local Delta* 0.15, far below the limit 2) it is a numerical undershoot and the
    message suggests 'fv'; after one already at T~ = 0.006 (Delta* 1.94) not."""
    pde = ConfinedGasPDE(0.9, 0.15, scheme="fd")
    pde.check(one_cold_cell(t_accepted), 0.0, GRID)   # accepted
    out = pde.make_rhs(GRID)(one_cold_cell(0.005), 0.0)
    assert np.all(np.isnan(out))
    text = str(pde.stage_failure("a test"))
    assert "in a time-step stage (a test): local Delta* = 2.121" in text and "limit 2" in text
    assert f"had T/T_H >= {t_accepted:.3g} everywhere" in text and verdict in text
    assert ("'fv'" in text) == (t_accepted == 1.0)
