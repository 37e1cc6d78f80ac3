"""The spectral scheme's gradients of the primitives, by the chain rule from the state's spectrum
(:func:`confgas.pde.spectral.primitive_gradient`), against their exact values and against the direct spectral
derivative of the primitives (which differs from the exact one by the aliasing of the primitives' spectra)."""

import numpy as np

from confgas.pde import make_grid
from confgas.pde.schemes import get
from confgas.pde.spectral import primitive_gradient, symbols

EPS = np.finfo(float).eps
BOX, SHAPE = (20.0, 15.0), (24, 18)


def conservative(x, y):
    """Band-limited (N, M_x, M_y, E) and their exact gradients (2, 4, ...) at the points (x, y): a few modes of
    low wavenumber (far inside the 2/3 band of SHAPE), T~ > 0.7 everywhere; their quotients (the primitives) are
    not band-limited."""
    k1, k2 = 2 * np.pi / BOX[0], 2 * np.pi / BOX[1]
    a, b = k1 * x, k2 * y
    u = np.array([1 + 0.3 * np.cos(a) + 0.2 * np.sin(a + b), 0.1 * np.sin(a) + 0.05 * np.cos(2 * b),
                  0.1 * np.cos(a + b), 0.5 + 0.1 * np.cos(a) + 0.05 * np.sin(2 * b)])
    du = np.array([[-0.3 * k1 * np.sin(a) + 0.2 * k1 * np.cos(a + b), 0.1 * k1 * np.cos(a),
                    -0.1 * k1 * np.sin(a + b), -0.1 * k1 * np.sin(a)],
                   [0.2 * k2 * np.cos(a + b), -0.1 * k2 * np.sin(2 * b), -0.1 * k2 * np.sin(a + b),
                    0.1 * k2 * np.cos(2 * b)]])
    return u, du


def primitives(u, du):
    """(omega_x, omega_y, T~) of ``u`` and their exact gradients (2, 3, ...) by the quotient rule on the exact
    ``du`` (T~ = 2E/N - |M|^2/N^2 written out, independent of the kernel's form)."""
    n, mx, my, e = u
    p = np.array([mx / n, my / n, 2 * e / n - (mx ** 2 + my ** 2) / n ** 2])
    dp = np.array([[(d[1] * n - mx * d[0]) / n ** 2, (d[2] * n - my * d[0]) / n ** 2,
                    2 * (d[3] * n - e * d[0]) / n ** 2
                    - 2 * ((mx * d[1] + my * d[2]) * n - (mx ** 2 + my ** 2) * d[0]) / n ** 3] for d in du])
    return p, dp


def test_chain_rule_gradients_are_exact_and_differ_from_the_direct_derivative_by_the_aliasing():
    grid = make_grid(BOX, SHAPE)
    disc = get("spectral")(grid, None)
    x, y = np.moveaxis(grid.cell_coords, -1, 0)
    u, du_exact = conservative(x, y)
    p, dp_exact = primitives(u, du_exact)
    gx, gy, _ = symbols(grid)
    u_hat = disc.fft(u)
    du = np.array([disc.ifft(gx * u_hat), disc.ifft(gy * u_hat)])       # exact for the band-limited state
    chain = np.array([primitive_gradient(u[0], *p, *du[a]) for a in range(2)])
    p_hat = disc.fft(p)
    direct = np.array([disc.ifft(gx * p_hat), disc.ifft(gy * p_hat)])    # the scheme's gradients before
    # rounding: each spectral derivative carries ~eps log2(nx ny) |f| |k|_max per mode, summed over <= nx ny / 4
    # modes of an O(1) field: < 1e-13; the kernel's few operations on O(1) values add ~10 eps
    assert np.abs(chain - dp_exact).max() < 1e-12
    # aliasing: the direct derivative of the interpolant of a primitive f = sum c_k e^{ik.x} misses, at every node,
    # at most sum (|k_a| + K_a/2) |c_k| over the modes not strictly inside the grid's band (K_a/2 its Nyquist
    # wavenumber: an aliased mode's derivative is off by at most that); the c_k from the primitives on a grid 8x
    # finer (their own aliasing there ~1e-40 of the tail, below rounding), margin 2 for that rounding
    fine = make_grid(BOX, (8 * SHAPE[0], 8 * SHAPE[1]))
    xf, yf = np.moveaxis(fine.cell_coords, -1, 0)
    c = np.abs(np.fft.fft2(primitives(*conservative(xf, yf))[0])) / xf.size
    kx = 2 * np.pi * np.fft.fftfreq(xf.shape[0], BOX[0] / xf.shape[0])[:, None]
    ky = 2 * np.pi * np.fft.fftfreq(xf.shape[1], BOX[1] / xf.shape[1])[None, :]
    nyquist = np.pi / np.array(grid.discretization)
    outside = (np.abs(kx) >= nyquist[0]) | (np.abs(ky) >= nyquist[1])
    bound = [2 * ((np.abs(k) + nyq) * outside * c).sum(axis=(-2, -1)) for k, nyq in zip((kx, ky), nyquist)]
    bound = np.array(bound)[:, :, None, None]
    assert np.all(np.abs(direct - dp_exact) <= bound)
    assert np.all(np.abs(chain - direct) <= bound + 1e-12)
    # the aliasing is far above rounding here, so the check above tells the two derivatives apart
    assert np.abs(direct - dp_exact).max() > 1e3 * np.abs(chain - dp_exact).max()
