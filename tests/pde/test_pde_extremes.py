"""Stiff and extreme cases run stably and still follow the linear theory."""

import numpy as np
import pytest
from pde_helpers import linear_reference, relative_error, run_mode

AMPS = dict(rho=1e-4, w_par=1e-4, w_perp=1e-4, theta=-1e-4)


@pytest.mark.parametrize("alpha, delta_star0, s_end, amplitude, tolerance", [
    (0.99, 1e-6, 50, 1e-4, 1e-12), (0.99, 1.0, 50, 1e-4, 1e-12), (0.5, 1.0, 50, 1e-4, 1e-12),
    # alpha = 0.5 near the HCS: every box mode with k < k_perp = 1.66 grows ~e^{0.46 s}; the gas
    # turns nonlinear (T/T_H from 1e-4 to 3) by s ~ 20 from 1e-4, so start at 1e-6, stop at 15
    (0.5, 1e-6, 15, 1e-6, 1e-13)])
def test_extreme_alpha_and_delta(alpha, delta_star0, s_end, amplitude, tolerance):
    """k = 0.2, 16^2 spectral.  Nonlinear correction ~(peak amplitude)^2 relative, time error
    ~ tolerance x steps / amplitude: each <~ 1e-5 here; accepted 1e-4 relative per field."""
    s = np.linspace(0, s_end, 16)
    amps = {f: a * amplitude / 1e-4 for f, a in AMPS.items()}
    got = run_mode(alpha, delta_star0, 0.2, amps, s, n=16, tolerance=tolerance)
    err = relative_error(got, linear_reference(alpha, delta_star0, 0.2, amps, s))
    assert np.all(err < 1e-4), err


@pytest.mark.parametrize("solver", ["imex", pytest.param("runge-kutta", marks=pytest.mark.slow)])
def test_short_wave_k2(solver):
    """k = 2 (kh = 0.2 on 32^2, lambda ~ -eta k_max^2 ~ -90): diffusion-limited for explicit RK
    (4.4 s), IMEX steps at its accuracy limit (0.4 s).  Tolerance 1e-9 absolute on amplitude
    1e-5: measured errors 5e-9 (RK), 4e-5 (IMEX); accepted 1e-4."""
    s = np.linspace(0, 20, 11)
    amps = {f: 0.1 * a for f, a in AMPS.items()}
    got = run_mode(0.9, 1e-3, 2.0, amps, s, n=32, solver=solver, tolerance=1e-9)
    err = relative_error(got, linear_reference(0.9, 1e-3, 2.0, amps, s))
    assert np.all(err < 1e-4), err


@pytest.mark.slow
def test_fig4_on_128_grid_with_imex():
    """128^2 (kh = 0.05): explicit RK is held by diffusion (11.9 s to s = 20), IMEX 4.5 s at
    tolerance 1e-9 with errors <= 7e-6 (measured); accepted 2e-5."""
    s = np.linspace(0, 20, 11)
    amps = dict(rho=1e-4, w_par=1e-4, w_perp=1e-5, theta=-1e-4)
    got = run_mode(0.9, 1e-3, 0.2, amps, s, n=128, solver="imex", tolerance=1e-9)
    err = relative_error(got, linear_reference(0.9, 1e-3, 0.2, amps, s))
    assert np.all(err < 2e-5), err


def test_seed_md_run_cools_1e7_fold():
    """The seed's MD scene: alpha = 0.7, Delta*(0) = 7.07e-5 (T_st/T(0) = 9.6884e-8, docs/checkpoints.md),
    k = 2 pi l/L = 0.6283, to s = 100.  The scaled fields stay O(1) while T_H falls 1e7-fold;
    k < k_perp = 1.21, so the shear mode grows before the steady state; the nonlinear correction is
    5.6e-5 relative at amplitude 1e-4, 1.6e-6 at 1e-5 (measured, ∝ A^2); accepted 1e-5."""
    from confgas.pde import ConfinedGasPDE
    s = np.linspace(0, 100, 51)
    d0, k = 1e-4 / np.sqrt(2), 2 * np.pi / 10
    amps = {f: 0.1 * a for f, a in AMPS.items()}
    got = run_mode(0.7, d0, k, amps, s, n=16, tolerance=1e-12)
    err = relative_error(got, linear_reference(0.7, d0, k, amps, s))
    assert np.all(err < 1e-5), err
    ratio = ConfinedGasPDE(0.7, d0).reference
    ratio.extend(100.0)
    assert ratio.temperature_ratio(100.0) == pytest.approx(9.6884e-8, rel=1e-4)
