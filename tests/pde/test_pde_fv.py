"""The shock-capturing finite-volume scheme ``"fv"`` (MUSCL/minmod + Rusanov, :mod:`confgas.pde.fv`)."""

import h5py
import numpy as np
import pytest
from pde import trackers
from pde_helpers import CASES, linear_reference, relative_error, run_mode

from confgas.errors import UnphysicalStateError
from confgas.pde import ConfinedGasPDE, fv, initial, make_grid
from confgas.pde.run import run
from confgas.theory import steady_state


def test_minmod_limiter():
    """The one-sided difference of smaller modulus when they agree in sign (exact for a linear
    profile), zero at an extremum; so a face value (cell value + slope/2) stays between the
    neighbouring cell values."""
    assert fv.minmod(1.0, 1.0) == 1.0
    assert fv.minmod(1.0, 3.0) == 1.0 and fv.minmod(-3.0, -2.0) == -2.0
    assert fv.minmod(-1.0, 2.0) == 0.0 and fv.minmod(0.0, 2.0) == 0.0
    rng = np.random.default_rng(1)
    for a, b in rng.normal(size=(100, 2)):
        assert abs(fv.minmod(a, b)) <= min(abs(a), abs(b))


def test_rusanov_flux_is_consistent_and_upwinds():
    """Equal states: the Euler flux itself (N w_a, N w_a w + p e_a, (E + p) w_a with p = N T~/2).
    A density jump at rest: the dissipation -(c/2) dN with c = sqrt(T~) = sqrt(gamma p/N), gamma = 2."""
    n, wx, wy, t = 1.3, 0.4, -0.2, 0.7
    p, e = n * t / 2, n * t / 2 + n * (wx ** 2 + wy ** 2) / 2
    got = fv.rusanov(0, n, wx, wy, t, 1.0, 1.0, n, wx, wy, t, 1.0, 1.0)
    assert np.allclose(got, [n * wx, n * wx * wx + p, n * wx * wy, (e + p) * wx], rtol=1e-14)
    got = fv.rusanov(1, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 2.0, 0.0, 0.0, 1.0, 1.0, 1.0)
    c = np.sqrt(1.0)
    assert np.allclose(got, [-c / 2 * 1.0, 0.0, (0.5 + 1.0) / 2, -c / 2 * 0.5], rtol=1e-14)


@pytest.mark.parametrize("axes", [(0,), (0, 1)])
def test_fv_damps_the_density_checkerboard(axes):
    """A density checkerboard at rest (T~ = 1): every cell is an extremum, the minmod slopes
    vanish, the mean pressure and mass fluxes through each face cancel and the Rusanov term
    -(c/2) dN with c = sqrt(T~) = 1 gives d rho/ds = -(2/h_a) rho per checkered axis exactly
    (the rate of the FD scheme's Rhie–Chow term, 4 BETA/h with BETA = 1/2).  Linear in the
    amplitude, so round-off plus O(amplitude) = 1e-6 relative."""
    pde = ConfinedGasPDE(0.9, steady_state(0.9).delta_star, scheme="fv")
    grid = make_grid([16.0, 12.0], (16, 12))
    i, j = np.indices(grid.shape)
    cb = (-1.0) ** sum((i, j)[a] for a in axes)
    zero = np.zeros(grid.shape)
    u = initial.from_primitives(grid, 1e-6 * cb, zero, zero, zero).data
    rate = pde.make_rhs(grid)(u, 0.0)
    expected = -sum(2 / grid.discretization[a] for a in axes) * 1e-6 * cb
    assert np.abs(rate[0] - expected).max() < 1e-6 * np.abs(expected).max()


def test_fv_rejects_imex():
    """The IMEX implicit part is the scheme's linearisation; the limited scheme has none."""
    pde = ConfinedGasPDE(0.9, 1e-3, scheme="fv")
    state = initial.with_modes(make_grid([10.0, 10.0], (8, 8)), [{"k": (2 * np.pi / 10, 0), "rho": 1e-3}])
    with pytest.raises(ValueError, match="imex"):
        pde.solve(state, 1.0, tracker=None, solver="imex")


def test_fv_mode_follows_linear_theory_at_second_order():
    """Fig. 4 mode (amplitudes 0.1 x the seed's, as test_pde_linear) at 16^2, 32^2, 64^2 against
    (2.18)–(2.20).  The nonlinear part (~4e-6) and the time error (tolerance 1e-11) are far below
    the space error at these grids (>= 1e-2), so the error ratio per halving of h measures the
    spatial order (k h = 0.39, 0.20, 0.10).  Measured max errors 0.448, 0.127, 0.0272 (w_perp):
    orders 1.82, 2.23 (rho alone: 2.02, 2.11); the minmod clipping at the extrema costs a little
    at the coarsest grid.  The 64^2 error is 4.5x the FD scheme's (6.1e-3): the one-sided minmod
    slopes have a larger O(h^2) constant than the centred face means.  Accepted: orders in
    (1.6, 2.6) (a 1st-order scheme gives 1) and the 64^2 error below 5e-2."""
    alpha, d0, k, amps = CASES["fig4"]
    amps = {f: 0.1 * a for f, a in amps.items()}
    s = np.linspace(0, 100, 26)
    ref = linear_reference(alpha, d0, k, amps, s)
    errors = np.array([relative_error(run_mode(alpha, d0, k, amps, s, scheme="fv", n=n, tolerance=1e-11), ref).max()
                       for n in (16, 32, 64)])
    orders = np.log2(errors[:-1] / errors[1:])
    print("fv Fig. 4 errors", errors, "orders", orders)
    assert np.all((orders > 1.6) & (orders < 2.6)), orders
    assert errors[-1] < 5e-2, errors


ALPHA = 0.9


def colliding_streams(scheme, amplitude=2.0, length=100.0, nx=64, ny=4):
    """Quasi-1D colliding streams w_x = A tanh[(L/(2 pi a)) sin(2 pi x/L)] (width a = 4 h; a
    compression at L/2 and an expansion at 0, Mach A at T~ = 1) at the steady Delta*_st, where
    the reference is constant.  The cells (h = 1.6 l) are coarser than the viscous shock width
    (a few mean free paths ~ l), so the two shocks leaving the collision are under-resolved."""
    pde = ConfinedGasPDE(ALPHA, steady_state(ALPHA).delta_star, scheme=scheme)
    grid = make_grid([length, length * ny / nx], (nx, ny))
    x = grid.cell_coords[..., 0]
    width = 4 * length / nx
    wx = amplitude * np.tanh(length / (2 * np.pi * width) * np.sin(2 * np.pi * x / length))
    zero = np.zeros_like(x)
    return pde, pde.project(initial.from_primitives(grid, zero, wx, zero, zero))


def total_variation(f):
    """Total variation along x (periodic) of a row."""
    return np.abs(np.diff(f, append=f[:1])).sum()


def test_fv_runs_through_colliding_streams():
    """Mach-2 collision to s = 20 (the shocks have formed by s ~ 2 and travelled ~10 cells).
    Positive N and T~ throughout; no spurious oscillations: TV(w_x) never exceeds its initial
    value (the shocks only remove variation; measured: 7.90 -> 5.19, max ratio 1.000) and N keeps
    a single maximum and minimum, TV(N) = 2 (max N - min N) (measured ratio 1.000); accepted 1 %
    above.  The state stays quasi-1D (y-variation at round-off, accepted 1e-10)."""
    pde, state = colliding_streams("fv")
    tv0 = total_variation(state.data[1, :, 0] / state.data[0, :, 0])
    samples = []
    pde.solve(state, 20.0, tracker=[trackers.CallbackTracker(lambda f, t: samples.append(f.data.copy()),
                                                             interrupts=1.0)], adaptive=True, tolerance=1e-6)
    assert len(samples) == 21
    for u in samples:
        n = u[0]
        t = 2 * u[3] / n - (u[1] ** 2 + u[2] ** 2) / n ** 2
        assert n.min() > 0 and t.min() > 0
        assert np.abs(u - u[:, :, :1]).max() < 1e-10
        assert total_variation(u[1, :, 0] / n[:, 0]) <= 1.01 * tv0
        assert total_variation(n[:, 0]) <= 1.01 * 2 * (n.max() - n.min())
    n = samples[-1][0]
    assert n.max() > 1.5 and n.min() < 0.5       # a strong compression and expansion happened


def test_spectral_fails_on_colliding_streams(tmp_path):
    """The same collision with the spectral scheme: Gibbs undershoots at the steepening front
    drive T~ through zero within a few collision times (measured s ~ 2-4); the run stops with
    UnphysicalStateError.  This is the failure the fv scheme removes."""
    pde, state = colliding_streams("spectral")
    with pytest.raises(UnphysicalStateError):
        run(pde, state, 20.0, tmp_path / "shock.h5", tolerance=1e-6, progress=False)


@pytest.mark.slow
def test_fv_runs_the_md_started_spontaneous_case(tmp_path):
    """The alpha = 0.7 spontaneous run started from MD fields (seed 2 on 64^2, L = 10, tolerance
    1e-7, as the scene sweep_spontaneous_seeds ran it before it moved to weno): the spectral scheme
    stops at s ~ 11.4 (UnphysicalStateError, T~ -> 0 at shocklets; fd fails too); fv runs to s = 40
    with positive N and T~ (measured: 324 s wall time).  The MD trajectory up to tau_start = 10 and
    its coarse-grained fields are made here."""
    from confgas.analysis import spontaneous

    sec = {**spontaneous.DEFAULTS, "seed": 2, "tau_max": 10.5, "sample_every": 0.5, "tau_start": 10.0}
    md_path = spontaneous.run_md(sec, 0.7, 7.0710678118654756e-05, tmp_path)
    (rho, w_x, w_y, theta), d_start = spontaneous.start_fields(md_path, sec, 10.0)
    pde = ConfinedGasPDE(0.7, d_start, scheme="fv")
    grid = make_grid([10.0, 10.0], (64, 64))
    state = initial.from_primitives(grid, rho, w_x, w_y, theta)
    path, final, _ = run(pde, state, 40.0, tmp_path / "md_case.h5", tolerance=1e-7, progress=False)
    with h5py.File(path) as h:
        assert h["pde"].attrs["status"] == "complete"
    n = final.data[0]
    assert n.min() > 0
    assert (2 * final.data[3] / n - (final.data[1] ** 2 + final.data[2] ** 2) / n ** 2).min() > 0
