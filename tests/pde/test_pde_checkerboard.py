"""FD checkerboards (k_a h_a = pi) decay at the rates the scheme's Fourier symbols predict.

At k_a h_a = pi the central gradient vanishes (sin(k h) = 0), so the velocity decouples from
(rho, theta): the velocity checkerboard is damped by the compact viscous term, and (rho, theta)
evolve by the 2x2 block of the linear operator (:func:`confgas.pde.imex.longitudinal_block` with
the symbols of :func:`confgas.pde.fd.symbols`).  Without the Rhie–Chow term (pc = 0) that block has the
eigenvalue 0 exactly: a density checkerboard at (nearly) uniform temperature, i.e. a pressure
checkerboard, is neutral, and a constant-pressure (rho = -theta) checkerboard only loses its
temperature part by conduction and leaves that neutral mode behind.  With pc < 0 both eigenvalues
are negative, the slow one O(BETA/h).  The runs start at the steady state Delta*_st, so the
coefficients, hence the block, are constant in time.
"""

import numpy as np
import pytest
from pde import trackers
from scipy.linalg import expm

from confgas.pde import ConfinedGasPDE, imex, initial, make_grid
from confgas.pde.fd import BETA
from confgas.pde.modes import primitive_fields
from confgas.theory import steady_state

ALPHA = 0.9
N = 16
BOX = (16.0, 12.0)             # h = (1, 0.75): the two axes have different rates
EPS = 1e-3


def rho_theta_block(pde, grid, index, *, coupling=True):
    """The (rho, theta) block of the linear operator at the rfft2 index of the checkerboard."""
    gk, _, _, lap, pc, _ = (v[index] for v in imex.operator_symbols(pde.discretisation(grid)))
    a = np.empty((3, 3), dtype=complex)
    imex.longitudinal_block(gk, lap, pc if coupling else 0.0, imex.operator_rates(pde, 0.0), a)
    assert np.abs(a[np.ix_([1], [0, 2])]).max() < 1e-14      # velocity decoupled at k h = pi
    return a[np.ix_([0, 2], [0, 2])].real


@pytest.mark.parametrize("axes, rho, theta", [
    ((1, 0), 1.0, 0.0),        # pressure checkerboard along x
    ((0, 1), 1.0, 0.0),        # along y
    ((1, 1), 1.0, 0.0),        # both
    ((1, 1), 1.0, -1.0),       # constant pressure
], ids=["p-x", "p-y", "p-xy", "rho-theta-xy"])
def test_fd_checkerboard_decays_at_predicted_rate(axes, rho, theta):
    """Explicit RK45 run of a checkerboard (amplitude EPS = 1e-3) against exp(A s) of the symbol
    block, over 4 slow e-folding times.

    Tolerances: the quadratic self-interaction of a checkerboard goes to k = 0 only, so the
    nonlinear correction of the mode is at most O(EPS^2) = 1e-6 relative; the time error at
    tolerance 1e-12 (absolute per step) is ~1e-9 of the amplitude per step.  Trajectory: measured
    <= 2.4e-7 of the initial amplitude, accepted 2e-6.  Decay rate over the last two e-folding
    times (amplitude >= e^-4): measured within 2e-7 (relative) of the predicted one, accepted
    1e-5; BETA off by 1 % moves it by ~1e-2.  Initial d rho/ds from the RHS: p is exactly linear
    in EPS for these states (p = N/2 at T~ = 1; p uniform if rho = -theta), so round-off
    (measured 1e-13), accepted 1e-9."""
    pde = ConfinedGasPDE(ALPHA, steady_state(ALPHA).delta_star, scheme="fd")
    grid = make_grid(BOX, (N, N))
    index = (axes[0] * N // 2, axes[1] * N // 2)
    block = rho_theta_block(pde, grid, index)
    slow = -max(np.linalg.eigvals(block).real)
    assert abs(max(np.linalg.eigvals(rho_theta_block(pde, grid, index, coupling=False)).real)) < 1e-12
    s = np.linspace(0.0, 4.0, 9) / slow

    i, j = np.meshgrid(np.arange(N), np.arange(N), indexing="ij")
    sign = (-1.0) ** (axes[0] * i + axes[1] * j)
    state = initial.from_primitives(grid, EPS * rho * sign, 0 * sign, 0 * sign, EPS * theta * sign)

    def amplitudes(u):
        return np.array([np.mean(q * sign) / EPS for q in primitive_fields(u)])

    # initial d rho/ds = (pc/2)(rho + theta): -2 BETA/h per axis if theta = 0, zero at constant p
    h = np.array(grid.discretization)
    assert np.isclose(-block[0, 0], 2 * BETA * np.sum(np.array(axes) / h), rtol=1e-12)
    rate0 = np.mean(pde.make_rhs(grid)(state.data, 0.0)[0] * sign) / EPS      # d rho/ds = dN/ds
    assert abs(rate0 - block[0] @ [rho, theta]) < 1e-9 * abs(block[0, 0])

    got = []
    tracker = trackers.CallbackTracker(lambda f, t: got.append(amplitudes(f.data)), interrupts=s[1])
    pde.solve(state, s[-1], tracker=[tracker], adaptive=True, tolerance=1e-12)
    got = np.array(got[: len(s)])
    predicted = np.array([expm(block * x) @ [rho, theta] for x in s])
    assert np.abs(got[:, [0, 3]] - predicted).max() < 2e-6
    assert np.abs(got[:, 1:3]).max() < 1e-12

    def late_rate(x):
        return -np.log(x[-1, 0] / x[-5, 0]) / (s[-1] - s[-5])

    print(f"{axes} rho={rho} theta={theta}: late rate measured {late_rate(got):.6f}, predicted "
          f"{late_rate(predicted):.6f} (slow eigenvalue {slow:.6f}, with pc = 0: 0)")
    assert abs(late_rate(got) / late_rate(predicted) - 1) < 1e-5
