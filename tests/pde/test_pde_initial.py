"""Initial states and the mode definition: exact round trips."""

import numpy as np
import pytest

from confgas.pde import initial, make_grid, mode_amplitudes


def test_modes_round_trip_exactly():
    """Several modes (oblique, complex) are recovered to round-off by the discrete projection;
    a second-order term (omega = M/N) is avoided by giving only one field per wavevector."""
    grid = make_grid([30.0, 20.0], (24, 16))
    k1, k2, k3 = (2 * np.pi / 30, 0), (2 * 2 * np.pi / 30, 2 * np.pi / 20), (0, 3 * 2 * np.pi / 20)
    modes = [dict(k=k1, rho=1e-3 + 2e-3j), dict(k=k2, w_perp=-3e-3j), dict(k=k3, theta=5e-4)]
    amp = mode_amplitudes(initial.with_modes(grid, modes).data, grid, [k1, k2, k3])
    assert amp[0, 0] == pytest.approx(1e-3 + 2e-3j, abs=1e-16)
    assert amp[1, 2] == pytest.approx(-3e-3j, abs=1e-16)
    assert amp[2, 3] == pytest.approx(5e-4, abs=1e-16)


def test_velocity_mode_projection_is_exact_for_velocity():
    """w_par along an oblique wavevector: omega = M/N recovers it exactly with rho = 0."""
    grid = make_grid([30.0, 30.0], (16, 16))
    k = (2 * np.pi / 30, 2 * np.pi / 30)
    amp = mode_amplitudes(initial.with_modes(grid, [dict(k=k, w_par=0.01 - 0.02j, w_perp=0.003)]).data, grid, [k])
    assert amp[0, 1] == pytest.approx(0.01 - 0.02j, abs=1e-15)
    assert amp[0, 2] == pytest.approx(0.003, abs=1e-15)


def test_random_fields_reproducible_and_sized():
    grid = make_grid([30.0, 30.0], (16, 16))
    a = initial.random_fields(grid, 0.01, 1.0, seed=7).data
    b = initial.random_fields(grid, 0.01, 1.0, seed=7).data
    c = initial.random_fields(grid, 0.01, 1.0, seed=8).data
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert np.sqrt(np.mean((a[0] - 1) ** 2)) == pytest.approx(0.01, rel=1e-12)


def test_arrays_round_trip():
    grid = make_grid([10.0, 10.0], (8, 8))
    rng = np.random.default_rng(1)
    fields = 0.1 * rng.standard_normal((4, 8, 8))
    from confgas.pde.modes import primitive_fields
    back = primitive_fields(initial.from_primitives(grid, *fields).data)
    assert np.abs(np.array(back) - fields).max() < 1e-14


@pytest.mark.parametrize("bad, match", [
    (dict(k=0.1234, rho=1e-3), "not a multiple"), (dict(k=100.0, rho=1e-3), "not a multiple|Nyquist"),
    (dict(k=2 * np.pi / 10 * 4, rho=1e-3), "Nyquist"), (dict(k=2 * np.pi / 10, rh=1e-3), "unknown mode keys")])
def test_bad_modes_are_rejected(bad, match):
    grid = make_grid([10.0, 10.0], (8, 8))
    with pytest.raises(ValueError, match=match):
        initial.with_modes(grid, [bad])


def test_unphysical_initial_fields_are_rejected():
    grid = make_grid([10.0, 10.0], (8, 8))
    with pytest.raises(ValueError, match="rho and theta"):
        initial.from_primitives(grid, -1.5, 0, 0, 0)


def test_amplitudes_from_one_fft_equal_the_direct_projection():
    """mode_amplitudes reads all wavevectors (negative, oblique, k = 0) off one FFT; the direct sum of
    mode_amplitude is the definition. Both sum n = 120 terms: rounding <= 2 n eps max|f| each."""
    from confgas.pde.modes import directions, mode_amplitude, primitive_fields

    grid = make_grid([10.0, 7.0], (12, 10))
    rng = np.random.default_rng(0)
    u = np.stack([1 + 0.1 * rng.normal(size=(12, 10)), 0.1 * rng.normal(size=(12, 10)),
                  0.1 * rng.normal(size=(12, 10)), 0.5 + 0.05 * rng.normal(size=(12, 10))])
    ks = [(2 * np.pi / 10 * mx, 2 * np.pi / 7 * my) for mx in range(-3, 4) for my in range(-3, 4)]
    rho, wx, wy, theta = primitive_fields(u)
    want = []
    for k in ks:
        par, perp = directions(k)
        fields = (rho, par[0] * wx + par[1] * wy, perp[0] * wx + perp[1] * wy, theta)
        want.append([mode_amplitude(f, grid, k) for f in fields])
    bound = 4 * 120 * np.finfo(float).eps * max(np.abs(f).max() for f in (rho, wx, wy, theta))
    np.testing.assert_allclose(mode_amplitudes(u, grid, ks), want, rtol=0, atol=bound)
