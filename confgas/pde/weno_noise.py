"""Stochastic fluxes of the ``"weno"`` scheme: Landau–Lifshitz noise on the faces, limited so that
no cell's internal energy is driven below a fraction of its own (docs/fluctuations.md#finite-volume-noise).

The covariances are those of :mod:`.noise` (one home, :func:`confgas.pde.noise.amplitudes`), drawn
on the faces instead of the cells: an x face carries the fluxes ``W_xx`` of M_x and ``W_xy`` of M_y
and the heat flux ``q_x``, a y face ``W_yx``, ``W_yy`` and ``q_y``, all independent with the variance
of a cell (``n* h/dV`` times the covariance at the face's mean of its two cells), the energy flux
``q + W_a . omega`` (the work of the random stress).  The momentum noise ``-(D_x W_x. + D_y W_y.)``
then has the continuum's covariance ``k^2 v d_ac`` per component, as the symmetric traceless
stress of :mod:`.noise` has.  The face fluxes get the scheme's correction
``G = (26 F_f - F_{f-1} - F_{f+1})/24`` (:mod:`.weno`), so the increment of a cell is ``-D C W``
with ``D`` the face difference and ``C`` the correction.  Because the scheme's normal derivative
``(1, -27, 27, -1)/(24 h)`` is ``C`` times the two-point difference, its diffusion operator with
constant coefficients is ``D C nu C D^T``, and the noise ``D C W`` has exactly the covariance
``-(L G + G L^T)`` of the discrete fluctuation–dissipation balance (Donev, Vanden-Eijnden, Garcia &
Bell 2010) along each axis, at every wavevector; only the cross terms of the stress (tangential
derivatives) match their normal counterparts to O(h^4).

Reconstruction: WENO-Z's nonlinear weights take the grid-scale roughness of the noise for a
discontinuity and switch to the lower-order stencils, whose upwind dissipation (without a noise to
balance it) lowers the structure factors of every resolved mode (-25 % for the density at k h = 0.8).
The smoothness indicators therefore get a floor of :data:`NOISE_SMOOTHNESS` times the cell's
equilibrium variance of each field (:func:`smoothness_floors`, set at each noise step): roughness
at the noise level is reconstructed with the linear fifth-order weights, structure well above it
(a cluster's edge in a cell of many particles) still with WENO-Z's.

Band-limited noise (``noise.k_max``): the face fluxes are projected on the modes ``|k| <= k_max``
before they are differenced, so the increment ``-D C W`` is too (``D`` and ``C`` are convolutions):
each mode of the band gets the noise of the full scheme, the others none, and the floors are those of
the band's fluctuation (``V/(n* M)`` particles a cell, :meth:`confgas.pde.noise.Noise.particles_per_cell`).

Positivity: mass has no noise, so N stays.  A step whose increment keeps every cell's internal energy
``E - |M|^2/(2N)`` above :data:`NOISE_FLOOR` of its own is taken as drawn.  For a cell that would fall
below it, its increment is split into its four faces' parts and the cooling noise, weights 1/5 (the
convex splitting of :mod:`.weno`), and each of its faces' noise is scaled by the largest ``theta`` in
[0, 1] for which ``u + 5 theta dU_f`` of both cells of the face keeps the floor (a concave quadratic in
theta), the cooling noise likewise; the internal energy being concave in (M, E), that cell then keeps
the floor.  Neighbours that fall below it through the change are treated alike, until none does (at
worst every face is limited).  Limiting only the cells that need it matters for band-limited noise,
whose smooth face fluxes are much larger than their differences.  A limited face is a (counted)
departure from the Gaussian statistics, rare where the cells hold many particles.
"""

import math

import numpy as np
from numba import njit

from .noise import amplitudes

NOISE_SMOOTHNESS = 100.0  # smoothness floor of the reconstruction: 100 x a cell's equilibrium variance of the field,
                          # ~10 x the smoothness indicators of white noise (7 and 13 x the variance)
N_FACE_NORMALS = 7   # standard normals per cell and step: W_xx, W_xy, q_x (x face), W_yx, W_yy, q_y (y face), xi
NOISE_FLOOR = 0.1    # a step's noise keeps each cell's internal energy above this fraction of its own
PARTS = 5.0          # the parts of a cell's increment: its four faces and the cooling noise


@njit(cache=True, error_model="numpy", inline="always")
def _theta(n, mx, my, e, dmx, dmy, de):
    """Largest theta in [0, 1] with ``e(u + PARTS theta dU) >= NOISE_FLOOR e(u)`` (``e`` the internal
    energy of the cell (n, mx, my), ``dU`` = (0, dmx, dmy, de))."""
    e0 = e - 0.5 * (mx * mx + my * my) / n
    b = PARTS * (de - (mx * dmx + my * dmy) / n)
    c = 0.5 * PARTS * PARTS * (dmx * dmx + dmy * dmy) / n
    room = (1.0 - NOISE_FLOOR) * e0
    if b - c >= -room:          # theta = 1 is admissible
        return 1.0
    disc = math.sqrt(b * b + 4.0 * c * room)
    return 2.0 * room / (disc - b) if b < 0.0 else (b + disc) / (2.0 * c)


def dissipation_symbol(kx, ky, dx, dy):
    """``|D_x C_x|^2 + |D_y C_y|^2`` at the wavevectors (kx, ky): the symbol of the scheme's
    constant-coefficient dissipation and of the noise's covariance (module docstring), per unit
    diffusivity: ``(4/h^2) sin^2(k h/2) (1 + sin^2(k h/2)/6)^2`` per axis."""
    sx, sy = np.sin(0.5 * kx * dx) ** 2, np.sin(0.5 * ky * dy) ** 2
    return 4 * sx / dx ** 2 * (1 + sx / 6) ** 2 + 4 * sy / dy ** 2 * (1 + sy / 6) ** 2


def project(field, band):
    """``field`` (..., nx, ny) projected on the rfft2-layout modes of ``band``."""
    return np.fft.irfft2(np.fft.rfft2(field) * band, s=field.shape[-2:])


@njit(cache=True, error_model="numpy")
def smoothness_floors(prim, cell_var, out):
    """``out`` (4, nx, ny): :data:`NOISE_SMOOTHNESS` times the equilibrium variance of each cell's mean
    N, w_x, w_y, T~ (``N n*/dV``, ``T~ n*/(2 N dV)`` twice, ``T~^2 n*/(N dV)``; ``cell_var = n*/dV`` times
    the largest amplitude factor): the floors below which the WENO reconstruction sees noise, not structure
    (module docstring)."""
    for i in range(prim.shape[1]):
        for j in range(prim.shape[2]):
            n, t = prim[0, i, j], prim[3, i, j]
            out[0, i, j] = NOISE_SMOOTHNESS * cell_var * n
            out[1, i, j] = out[2, i, j] = NOISE_SMOOTHNESS * cell_var * 0.5 * t / n
            out[3, i, j] = NOISE_SMOOTHNESS * cell_var * t * t / n


@njit(cache=True, error_model="numpy")
def face_fluxes(prim, coef, z, var, amp, raw, xi):
    """The step-integrated face-centre fluxes ``raw`` (2, 3, nx, ny: (M_x, M_y, E) through the upper x
    and y face of each cell) and the cooling noise ``xi`` (nx, ny) of the primitives ``prim`` and
    :mod:`.transport` prefactors ``coef``; ``z`` (:data:`N_FACE_NORMALS`, nx, ny) standard normals,
    ``var = n* h/dV``, ``amp`` = (A_S, A_q, A_z)."""
    _, nx, ny = prim.shape
    for i in range(nx):
        for j in range(ny):
            for a in range(2):
                i2, j2 = ((i + 1) % nx, j) if a == 0 else (i, (j + 1) % ny)
                t = 0.5 * (prim[3, i, j] + prim[3, i2, j2])
                s_amp, q_amp, _ = amplitudes(t, 0.5 * (coef[0, i, j] + coef[0, i2, j2]),
                                             0.5 * (coef[1, i, j] + coef[1, i2, j2]), 0.0, var, amp)
                sx, sy = s_amp * z[3 * a, i, j], s_amp * z[3 * a + 1, i, j]
                raw[a, 0, i, j], raw[a, 1, i, j] = sx, sy
                raw[a, 2, i, j] = (q_amp * z[3 * a + 2, i, j] + 0.5 * sx * (prim[1, i, j] + prim[1, i2, j2])
                                   + 0.5 * sy * (prim[2, i, j] + prim[2, i2, j2]))
            xi[i, j] = amplitudes(prim[3, i, j], 0.0, 0.0, coef[3, i, j], var, amp)[2] * z[6, i, j]


@njit(cache=True, error_model="numpy", inline="always")
def _internal(u, i, j):
    return u[3, i, j] - 0.5 * (u[1, i, j] ** 2 + u[2, i, j] ** 2) / u[0, i, j]


@njit(cache=True, error_model="numpy")
def limited_increment(u, raw, xi, dx, dy, out):
    """``out = u +`` the increment of the face fluxes ``raw`` and cooling noise ``xi`` (:func:`face_fluxes`,
    band-limited or not), limited where a cell would fall below :data:`NOISE_FLOOR` of its internal energy
    (module docstring).  Returns the number of limited faces and cells (cooling noise)."""
    _, nx, ny = u.shape
    inc = np.empty((2, 3, nx, ny))      # the increment -G/h of the lower cell (the upper one gets +G/h)
    for a, h in ((0, dx), (1, dy)):
        for i in range(nx):
            for j in range(ny):
                if a == 0:
                    lo, hi = raw[0, :, (i - 1) % nx, j], raw[0, :, (i + 1) % nx, j]
                else:
                    lo, hi = raw[1, :, i, (j - 1) % ny], raw[1, :, i, (j + 1) % ny]
                for v in range(3):
                    inc[a, v, i, j] = -(26.0 * raw[a, v, i, j] - lo[v] - hi[v]) / (24.0 * h)
    theta = np.ones((3, nx, ny))        # per upper x face, upper y face, cooling noise of each cell
    marked = np.zeros((nx, ny), dtype=np.bool_)
    while True:
        out[...] = u
        for i in range(nx):
            for j in range(ny):
                out[3, i, j] += theta[2, i, j] * xi[i, j]
                for a in range(2):
                    i2, j2 = ((i + 1) % nx, j) if a == 0 else (i, (j + 1) % ny)
                    for v in range(3):
                        out[1 + v, i, j] += theta[a, i, j] * inc[a, v, i, j]
                        out[1 + v, i2, j2] -= theta[a, i, j] * inc[a, v, i, j]
        fresh = 0
        for i in range(nx):
            for j in range(ny):
                if not marked[i, j] and _internal(out, i, j) < NOISE_FLOOR * _internal(u, i, j):
                    marked[i, j] = True
                    fresh += 1
                    n, mx, my, e = u[0, i, j], u[1, i, j], u[2, i, j], u[3, i, j]
                    if xi[i, j] < 0.0:
                        theta[2, i, j] = _theta(n, mx, my, e, 0.0, 0.0, xi[i, j])
                    # its four faces (upper x, upper y of itself; those of its lower neighbours) by the rule
                    for a, fi, fj in ((0, i, j), (1, i, j), (0, (i - 1) % nx, j), (1, i, (j - 1) % ny)):
                        i2, j2 = ((fi + 1) % nx, fj) if a == 0 else (fi, (fj + 1) % ny)
                        d = inc[a, :, fi, fj]
                        rule = min(_theta(u[0, fi, fj], u[1, fi, fj], u[2, fi, fj], u[3, fi, fj], d[0], d[1], d[2]),
                                   _theta(u[0, i2, j2], u[1, i2, j2], u[2, i2, j2], u[3, i2, j2],
                                          -d[0], -d[1], -d[2]))
                        theta[a, fi, fj] = min(theta[a, fi, fj], rule)
        if fresh == 0:
            return int(np.sum(theta < 1.0))
