"""Coarse-graining particles into smooth hydrodynamic fields (for starting the PDE from MD).

The fields are Fourier series truncated at ``|k| <= harmonics * 2 pi/L`` of the exact
density-weighted particle sums (the same sums as :mod:`confgas.analysis.modes`):

    n(r)/n     = sum_k (1/N) sum_i exp(-i k.r_i)              exp(i k.r)
    p(r)/n     = sum_k (1/N) sum_i v_i exp(-i k.r_i)          exp(i k.r)
    e(r)/n     = sum_k (1/N) sum_i |v_i|^2/2 exp(-i k.r_i)    exp(i k.r)

then ``u = p/n``, ``T = e/n - |u|^2/2`` and the scaled fields of seed (2.12)–(2.14) relative to the
box's kinetic temperature ``T0 = sum |v|^2/2N``: ``rho = n/n - 1``, ``w = u/sqrt(2 T0)``,
``theta = T/T0 - 1``.  Mass, momentum and energy of the box are kept exactly (k = 0 terms).
"""

import numpy as np


def coarse_grain(positions, velocities, box, shape, harmonics):
    """Fields ``(rho, w_x, w_y, theta)`` on the cell centres of a ``shape`` grid over the box.

    ``positions``/``box`` in any length unit (the grid spans the box).  Raises ``ValueError`` if
    the truncated series has n <= 0 or T <= 0 somewhere (use fewer ``harmonics``).
    """
    harmonics = int(harmonics)
    if harmonics < 1:
        raise ValueError(f"harmonics = {harmonics} must be >= 1")
    nx, ny = shape
    if 2 * harmonics >= min(nx, ny):
        raise ValueError(f"harmonics = {harmonics} needs a grid finer than {2 * harmonics} cells per side")
    n_part = len(positions)
    k0 = 2 * np.pi / box
    x = (np.arange(nx) + 0.5) * box / nx
    y = (np.arange(ny) + 0.5) * box / ny
    weights = np.column_stack([np.ones(n_part), velocities, 0.5 * np.sum(velocities**2, axis=1)])
    fields = np.zeros((4, nx, ny))
    for mx in range(-harmonics, harmonics + 1):
        for my in range(-harmonics, harmonics + 1):
            if mx * mx + my * my > harmonics * harmonics:
                continue
            phase = np.exp(-1j * k0 * (positions @ np.array([mx, my], dtype=float)))
            coeff = phase @ weights / n_part                         # (n, p_x, p_y, e) / n_bar
            wave = np.exp(1j * k0 * (mx * x[:, None] + my * y[None, :]))
            fields += np.real(coeff[:, None, None] * wave[None])
    dens, px, py, energy = fields
    t0 = 0.5 * np.mean(np.sum(velocities**2, axis=1))
    if np.any(dens <= 0):
        raise ValueError(f"coarse-grained density <= 0 with harmonics = {harmonics}; use fewer harmonics")
    ux, uy = px / dens, py / dens
    temp = energy / dens - 0.5 * (ux**2 + uy**2)
    if np.any(temp <= 0):
        raise ValueError(f"coarse-grained temperature <= 0 with harmonics = {harmonics}; use fewer harmonics")
    v0 = np.sqrt(2 * t0)
    return dens - 1, ux / v0, uy / v0, temp / t0 - 1
