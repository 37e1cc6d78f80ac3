"""Observables of the seed's Sec. 4: temperature, the Sonine coefficients a2 and a3, momentum and
the Fourier components (4.1)-(4.6) at ``k_min = 2 pi / L`` in both orientations.

Mode names are ``<field>_k<direction of k>``, each value is the pair (cos, sin) of
``sum_i f_i exp(-i k . r_i)``'s real and minus-imaginary parts, i.e. the seed's superscripts
(1) and (2). Velocities are scaled by the instantaneous thermal speed ``v0 = sqrt(2T)``:

* ``ux_ky`` (4.1)-(4.2) transverse u_x (Fig. 5), ``ux_kx`` (4.3)-(4.4) longitudinal u_x;
* ``uy_kx`` transverse u_y, ``uy_ky`` longitudinal u_y (Fig. 8);
* ``n_kx`` (4.5)-(4.6) and ``n_ky`` density (Fig. 6);
* ``theta_kx``, ``theta_ky`` temperature, ``f_i = |v_i|^2 / (2T) - 1``.
"""

import numpy as np

MODES = ("ux_ky", "ux_kx", "uy_kx", "uy_ky", "n_kx", "n_ky", "theta_kx", "theta_ky")


def sample(positions, velocities, box):
    """All observables of one configuration, as a dict of floats and arrays.

    ``temperature = sum_i |v_i|^2 / (2N)`` (m = 1, d = 2; the total momentum stays 0).
    """
    v2 = np.sum(velocities**2, axis=1)
    t = 0.5 * np.mean(v2)
    v0 = np.sqrt(2 * t)
    c2 = v2 / (2 * t)
    k_r = 2 * np.pi * positions / box
    waves = {"x": np.stack([np.cos(k_r[:, 0]), np.sin(k_r[:, 0])]),
             "y": np.stack([np.cos(k_r[:, 1]), np.sin(k_r[:, 1])])}
    fields = {"ux": velocities[:, 0] / v0, "uy": velocities[:, 1] / v0,
              "n": np.ones(len(v2)), "theta": c2 - 1}
    modes = {}
    for name in MODES:
        field, direction = name.split("_k")
        modes[name] = waves[direction] @ fields[field]
    return {
        "temperature": t,
        "a2": np.mean(c2 * c2) / 2 - 1,  # <S2(c^2)> = <c^4>/2 - 1, c = v / v0 (EQ §3)
        "a3": np.mean(1 - 3 * c2 + 1.5 * c2**2 - c2**3 / 6),  # <S3(c^2)>, next Sonine (Laguerre) coefficient
        "momentum": velocities.sum(axis=0),
        "modes": modes,
    }
