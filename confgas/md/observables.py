"""Observables of the seed's Sec. 4: temperature, the Sonine coefficients a2 and a3, momentum and
the Fourier components (4.1)-(4.6) at ``k_min = 2 pi / L`` in both orientations.

Mode names are ``<field>_k<direction of k>``, each value is the pair (cos, sin) of
``sum_i f_i exp(-i k . r_i)``'s real and minus-imaginary parts, i.e. the seed's superscripts
(1) and (2). Velocities are scaled by the instantaneous thermal speed ``v0 = sqrt(2T)``:

* ``ux_ky`` (4.1)-(4.2) transverse u_x (Fig. 5), ``ux_kx`` (4.3)-(4.4) longitudinal u_x;
* ``uy_kx`` transverse u_y, ``uy_ky`` longitudinal u_y (Fig. 8);
* ``n_kx`` (4.5)-(4.6) and ``n_ky`` density (Fig. 6);
* ``theta_kx``, ``theta_ky`` temperature, ``f_i = |v_i|^2 / (2T) - 1``.

All of them come from one Numba pass over the particles (:func:`sample_flat`), with
``cos``/``sin`` from a 1024-entry table and the angle-addition formula (exact to round-off, ~10x
cheaper than the library calls).
"""

import math

import numpy as np
from numba import njit

MODES = ("ux_ky", "ux_kx", "uy_kx", "uy_ky", "n_kx", "n_ky", "theta_kx", "theta_ky")
SCALARS = ("temperature", "a2", "a3")
# layout of the flat vector of sample_flat: SCALARS, momentum (2), then (cos, sin) of each mode
MOMENTUM = len(SCALARS)
FIRST_MODE = MOMENTUM + 2
SIZE = FIRST_MODE + 2 * len(MODES)
TABLE = 1024
COS = np.cos(2 * np.pi * np.arange(TABLE) / TABLE)
SIN = np.sin(2 * np.pi * np.arange(TABLE) / TABLE)


@njit(cache=True, error_model="numpy", inline="always")
def cos_sin_2pi(u):
    """``(cos 2 pi u, sin 2 pi u)``: table entry at the nearest multiple of 1/TABLE, rotated by
    the remainder ``|d| <= pi/TABLE`` (Taylor series to d^6, truncation < 1e-20)."""
    s = u * TABLE
    j = math.floor(s + 0.5)
    d = (s - j) * (2.0 * math.pi / TABLE)
    i = int(j) & (TABLE - 1)
    d2 = d * d
    cd = 1.0 + d2 * (-1.0 / 2.0 + d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0)))
    sd = d * (1.0 + d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0))))
    return COS[i] * cd - SIN[i] * sd, SIN[i] * cd + COS[i] * sd  # tables frozen into the kernel


@njit(cache=True, error_model="numpy", fastmath={"reassoc", "contract"})
def sample_flat(x_in, y_in, vx_in, vy_in, tloc_in, clock, box, out):
    """All observables at time ``clock`` of disks at ``(x, y)`` at their local times ``tloc``
    (positions ``x + vx (clock - tloc)``), written to ``out`` in the layout above. Strided
    inputs (columns of the engine's rows) are copied first: the pass then runs in SIMD lanes."""
    x, y = np.ascontiguousarray(x_in), np.ascontiguousarray(y_in)
    vx, vy = np.ascontiguousarray(vx_in), np.ascontiguousarray(vy_in)
    tloc = np.ascontiguousarray(tloc_in)
    n = x.shape[0]
    e = 0.0
    for i in range(n):
        e += vx[i] * vx[i] + vy[i] * vy[i]
    t = 0.5 * e / n  # sum |v|^2 / (2N), m = 1, d = 2
    v0 = math.sqrt(2.0 * t)
    s2 = s4 = s6 = px = py = 0.0
    # (field, wave) sums in the order of MODES, (cos, sin) each; scalars stay in registers
    a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = a8 = a9 = a10 = a11 = a12 = a13 = a14 = a15 = 0.0
    inv_2t, inv_v0, inv_box = 1.0 / (2.0 * t), 1.0 / v0, 1.0 / box
    for i in range(n):
        c2 = (vx[i] * vx[i] + vy[i] * vy[i]) * inv_2t
        s2 += c2
        s4 += c2 * c2
        s6 += c2 * c2 * c2
        px += vx[i]
        py += vy[i]
        cxk, sxk = cos_sin_2pi((x[i] + vx[i] * (clock - tloc[i])) * inv_box)
        cyk, syk = cos_sin_2pi((y[i] + vy[i] * (clock - tloc[i])) * inv_box)
        ux, uy, th = vx[i] * inv_v0, vy[i] * inv_v0, c2 - 1.0
        a0, a1, a2, a3 = a0 + ux * cyk, a1 + ux * syk, a2 + ux * cxk, a3 + ux * sxk
        a4, a5, a6, a7 = a4 + uy * cxk, a5 + uy * sxk, a6 + uy * cyk, a7 + uy * syk
        a8, a9, a10, a11 = a8 + cxk, a9 + sxk, a10 + cyk, a11 + syk
        a12, a13, a14, a15 = a12 + th * cxk, a13 + th * sxk, a14 + th * cyk, a15 + th * syk
    out[MOMENTUM], out[MOMENTUM + 1] = px, py
    for m, a in enumerate((a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, a12, a13, a14, a15)):
        out[FIRST_MODE + m] = a
    out[0] = t
    out[1] = s4 / (2.0 * n) - 1.0  # <S2(c^2)> = <c^4>/2 - 1, c = v / v0 (docs/theory.md#sonine-coefficient-a2)
    out[2] = (n - 3.0 * s2 + 1.5 * s4 - s6 / 6.0) / n  # <S3(c^2)>, next Sonine (Laguerre) coefficient


def unpack(flat):
    """The dict view of a flat sample: scalars as floats, ``momentum`` and ``modes[name]`` as
    (2,) arrays."""
    out = {name: float(flat[i]) for i, name in enumerate(SCALARS)}
    out["momentum"] = flat[MOMENTUM:MOMENTUM + 2].copy()
    out["modes"] = {name: flat[FIRST_MODE + 2 * m:FIRST_MODE + 2 * m + 2].copy() for m, name in enumerate(MODES)}
    return out


def sample(positions, velocities, box):
    """All observables of one configuration, as a dict of floats and arrays (:func:`unpack`).

    ``temperature = sum_i |v_i|^2 / (2N)`` (m = 1, d = 2; the total momentum stays 0).
    """
    pos, vel = np.asarray(positions, dtype=float), np.asarray(velocities, dtype=float)
    flat = np.empty(SIZE)
    sample_flat(pos[:, 0], pos[:, 1], vel[:, 0], vel[:, 1], np.zeros(len(pos)), 0.0, float(box), flat)
    return unpack(flat)
