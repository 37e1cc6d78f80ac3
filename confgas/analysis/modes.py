"""The one mode definition shared by linear theory, PDE and MD.

A real field ``f(l)`` carries a mode of complex amplitude ``A`` at wavevector ``k`` when
``f(l) = Re(A exp(i k.l))``; the projection is ``A = 2 <f exp(-i k.l)>`` (area average), the
convention of :mod:`confgas.pde.modes` and, being linear, the amplitude the linear theory
(2.18)–(2.20) evolves.  Lengths are in ``l = 1/(n sigma)``, velocities in the instantaneous
thermal speed ``v0 = sqrt(2T)``, the velocity split as ``w_par = w.k^``, ``w_perp = w.(z^ x k^)``
(so for k along y, ``w_perp = -u_x/v0``).

From particles the fields are the density-weighted sums (exact for the density; equal to the
primitive-field amplitudes to first order in the amplitude, which is where they are compared):

    rho_k   = (2/N) sum_i exp(-i k.r_i)
    w_k     = (2/N) sum_i (v_i/v0) exp(-i k.r_i)
    theta_k = (2/N) sum_i (|v_i|^2/(2T) - 1) exp(-i k.r_i)      T = sum_i |v_i|^2/(2N)

The MD records the seed's sums (4.1)–(4.6) as (cos, sin) pairs, ``sum f cos(k.r)`` and
``sum f sin(k.r)``; :func:`from_md_observables` converts them: ``A = 2 (cos - i sin)/N``.

The PDE records primitive-field amplitudes scaled by the homogeneous reference ``v0_H, T_H``;
:func:`from_pde` rescales them to the instantaneous kinetic temperature ``T`` (flow energy
included, as ``sum |v|^2/2N`` in MD): ``w -> w sqrt(T_H/T)``, ``theta -> (rho + theta) T_H/T - rho``,
with ``T/T_H = 2 E/N`` from the box totals (docs/hydrodynamics.md#nonlinear-equations reduced units).  Products of two
non-zero
modes that land on k are dropped (second order in the perturbation).
"""

from functools import lru_cache

import numpy as np

from ..theory.linear import MODE_FIELDS, directions

FIELDS = MODE_FIELDS   # the linear theory's (2.18)-(2.20) order
AMPLITUDE_UNITS = ("complex mode amplitude A = 2 <f exp(-i k.l)> of rho = n/n - 1, w = u/v0, theta = T/T - 1 "
                   "(docs/modes.md)")


def particle_modes(positions, velocities, box, wavevectors, length_unit):
    """Complex amplitudes (len(wavevectors), 4) of FIELDS from one particle configuration, all
    wavevectors from one non-uniform FFT (:class:`confgas.md.spectra.Spectra`).

    ``positions``, ``box`` in units sigma; ``wavevectors`` in units 1/l with ``l = length_unit`` (in
    sigma; ``l = box^2/N`` for the whole box), on the box's lattice ``2 pi m/box`` (ValueError otherwise).
    """
    k = np.asarray(wavevectors, dtype=float).reshape(-1, 2)
    m = k * box / (2 * np.pi * length_unit)
    if np.abs(m - np.round(m)).max(initial=0.0) > 1e-6:
        raise ValueError("wavevectors: not on the lattice 2 pi m/box of the periodic box")
    n, jx, jy, e = _spectra(float(box), np.round(m).astype(np.int64).tobytes())(positions, velocities).T
    count = len(positions)
    temperature = 0.5 * np.mean(np.sum(velocities**2, axis=1))
    v0 = np.sqrt(2 * temperature)
    out = np.empty((len(k), 4), dtype=complex)
    for i, kv in enumerate(k):
        par, perp = directions(kv)
        out[i] = 2 / count * np.array([n[i], (par[0] * jx[i] + par[1] * jy[i]) / v0,
                                       (perp[0] * jx[i] + perp[1] * jy[i]) / v0, e[i] / temperature - n[i]])
    return out


SIGMA = np.array([1.0, 1 / np.sqrt(2), 1 / np.sqrt(2), 1.0])   # per-particle spread of each field in FIELDS


def mode_noise(n_particles) -> np.ndarray:
    """Standard deviation of one mode amplitude of each field in FIELDS from N particles in equilibrium,
    ``2 sigma_f/sqrt(N)`` (the (2/N) sum of N independent terms of spread sigma_f; sigma_f = 1 for rho and
    theta, 1/sqrt 2 for each velocity component in units v0)."""
    return 2 * SIGMA / np.sqrt(n_particles)


@lru_cache(maxsize=8)
def _spectra(box, m_bytes):
    """One transform plan per box and set of modes (a trajectory samples the same modes every time)."""
    from ..md.spectra import Spectra

    return Spectra(box, np.frombuffer(m_bytes, dtype=np.int64).reshape(-1, 2))


def from_md_observables(modes: dict, n_particles: int, direction: str) -> np.ndarray:
    """Amplitudes (..., 4) of FIELDS at k_min along ``direction`` ('x' or 'y') from the MD's
    recorded sums (``modes[name]`` of shape (..., 2): cos and sin parts, see
    :mod:`confgas.md.observables`)."""
    if direction not in ("x", "y"):
        raise ValueError(f"direction = {direction!r} must be 'x' or 'y'")
    amp = {name: 2 * (np.asarray(v)[..., 0] - 1j * np.asarray(v)[..., 1]) / n_particles
           for name, v in modes.items()}
    if direction == "x":   # k^ = x^, z^ x k^ = y^
        fields = (amp["n_kx"], amp["ux_kx"], amp["uy_kx"], amp["theta_kx"])
    else:                  # k^ = y^, z^ x k^ = -x^
        fields = (amp["n_ky"], amp["uy_ky"], -amp["ux_ky"], amp["theta_ky"])
    return np.stack(fields, axis=-1)


def from_pde(amplitudes, totals) -> np.ndarray:
    """Canonical amplitudes from PDE output: ``amplitudes`` (n, K, 4) of FIELDS (primitive,
    reference-scaled) and ``totals`` (n, 4) = box integrals of (N, M_x, M_y, E)."""
    ratio = (2 * totals[:, 3] / totals[:, 0])[:, None]     # T/T_H, kinetic temperature of the box
    rho, w_par, w_perp, theta = np.moveaxis(np.asarray(amplitudes), -1, 0)
    scale = 1 / np.sqrt(ratio)
    return np.stack([rho, w_par * scale, w_perp * scale, (rho + theta) / ratio - rho], axis=-1)
