"""The shear mode (3.1)–(3.2) for every time stepper and discretisation (the Dedalus pattern).

A pure transverse wave omega = (0, f(x)) has omega.grad omega = 0 exactly; viscous heating feeds
back only at third order, so at amplitude 1e-3 the nonlinear correction is ~1e-6 relative.
"""

import numpy as np
import pytest
from pde_helpers import relative_error, run_mode

from confgas.theory import shear_mode

TABLEAUX = ["ars443", "ark3", "ark4", "ext4", "ext5"]
STEPPERS = [("runge-kutta", {}), *(("imex", {"tableau": t}) for t in TABLEAUX)]


@pytest.mark.parametrize("scheme", ["spectral", "fd"])
@pytest.mark.parametrize("solver, options", STEPPERS, ids=["rk45", *TABLEAUX])
def test_shear_mode_closed_form(scheme, solver, options):
    """alpha = 0.8 from Delta*(0) = 0.01, k = 0.5 (> k_perp at late times), s <= 30.  Spectral:
    nonlinear ~1e-6, time error ~ 1e-11 x steps / 1e-3 <~ 3e-6; measured 1.3-1.4e-6 for all
    steppers, accepted 5e-6.  FD 16^2 adds the viscous-symbol error, (k h)^2/12 ~ 0.03 of
    eta k^2 s ~ 1.1; measured 1.34e-2, accepted 2.5e-2, which a missing eta (error O(1)) or a
    wrong rescaling term (Delta* factor ~3) fails."""
    s = np.linspace(0, 30, 16)
    k = 0.5
    got = run_mode(0.8, 0.01, k, dict(w_perp=1e-3), s, scheme=scheme, n=16, solver=solver, tolerance=1e-11,
                   **options)
    ref = 1e-3 * shear_mode(0.8, 0.01, k, s[1:])
    err = relative_error(got[1:, 2:3], ref[:, None])
    assert err < (5e-6 if scheme == "spectral" else 2.5e-2), err
