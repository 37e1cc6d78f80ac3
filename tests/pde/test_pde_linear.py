"""Small-amplitude single modes reproduce the linear theory (2.18)–(2.20) in all four fields."""

import numpy as np
import pytest
from pde_helpers import CASES, linear_reference, relative_error, run_mode

S = np.linspace(0, 100, 26)


@pytest.mark.parametrize("case", ["fig3", "fig4"])
@pytest.mark.parametrize("solver", ["runge-kutta", "imex"])
def test_spectral_mode_follows_linear_theory(case, solver):
    """Amplitudes scaled to 1e-4 (0.1 x the seed's): the nonlinear correction of the fundamental
    is O(A^2) relative, ~1e-6 (measured: 1e-4 at A = 1e-3); the spectral space error of a single
    mode at 32^2 is ~1e-13 and the time error at tolerance 1e-11 (absolute, per step, fields O(1))
    ~ 1e-11 x steps / 1e-4 ~ 1e-5 at most.  Measured <= 3.9e-6 (w_perp, Fig. 4; the same for RK
    and IMEX, so it is the nonlinear part); tolerance 1e-5 relative to each field's maximum."""
    alpha, d0, k, amps = CASES[case]
    amps = {f: 0.1 * a for f, a in amps.items()}
    got = run_mode(alpha, d0, k, amps, S, solver=solver, tolerance=1e-11)
    err = relative_error(got, linear_reference(alpha, d0, k, amps, S))
    assert np.all(err < 1e-5), err


def test_fd_mode_follows_linear_theory():
    """FD at 64^2 (k h = 0.1 for Fig. 4): the phase error of the modified wavenumbers,
    (k h)^2/6 ~ 2e-3 per unit phase, accumulates over ~10 oscillations to ~1e-2 (measured
    6.1e-3, w_par); tolerance 1e-2, which a wrong coefficient fails (e.g. eta off by 5 % changes
    w_perp(100) by exp(-0.05 eta k^2 100) - 1 = 4 %)."""
    alpha, d0, k, amps = CASES["fig4"]
    amps = {f: 0.1 * a for f, a in amps.items()}
    got = run_mode(alpha, d0, k, amps, S, scheme="fd", n=64, tolerance=1e-11)
    err = relative_error(got, linear_reference(alpha, d0, k, amps, S))
    assert np.all(err < 1e-2), err
