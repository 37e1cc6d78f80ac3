"""Homogeneous hydrodynamics: Delta*_H(s), T_H(s), the MD clock tau(s) and real time t(s)
(docs/theory.md#homogeneous-state).

The state is integrated together with the normal solutions (the augmented system of docs/theory.md#normal-solutions),
started from the table's values at Delta*(0):

    dDelta*/ds = zeta* Delta*/2                (2.11) in the collision time s (2.15)
    dY/ds      = G(Delta*, Y)                  (ap.6)-(ap.9), (ap.16)
    dtau/ds    = sqrt(2 pi)(1 - a2/16)         collisions per particle
    dt/ds      = Delta*(s)/Delta*(0)           t in units of l/v0_H(0)

and T_H(s)/T_H(0) = (Delta*(0)/Delta*(s))^2.
"""

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ..params import check_range
from . import closed_forms as cf
from . import normal_solutions as ns
from .table import TransportTable

N_HOM = 1 + ns.N_FIELDS + 2   # (Delta*, Y, tau, t)


def augmented_rhs(alpha, d0, y, chi=1.0):
    """d/ds of (Delta*, a2, p, eta, kappa, mu, eps, tau, t) as a list (``y`` a list of floats:
    Python-float arithmetic is what keeps this hot path cheap).  At finite density the gas runs on the
    Enskog clock, ``chi`` times the seed's s (docs/enskog.md#homogeneous-state): every rate but dt/ds
    is multiplied by ``chi``."""
    d, a2 = y[0], y[1]
    rates = [cf.zeta(alpha, d, a2) * d / 2, *ns.rhs_s(alpha, d, y[1:1 + ns.N_FIELDS]), cf.collision_rate(a2)]
    return [chi * r for r in rates] + [d / d0] if chi != 1.0 else rates + [d / d0]


def initial_state(table: TransportTable, delta_star0: float) -> np.ndarray:
    """Augmented state at s = 0: Delta*(0), the normal solution there, tau = t = 0."""
    y = np.zeros(N_HOM)
    y[0] = delta_star0
    y[1:1 + ns.N_FIELDS] = table.normal_state(delta_star0)[:ns.N_FIELDS]
    return y


def check_s_grid(s) -> np.ndarray:
    """Output times: non-negative, finite and non-decreasing."""
    s = np.atleast_1d(np.asarray(check_range("s", s, 0.0), dtype=float))
    if s.ndim != 1 or np.any(np.diff(s) < 0):
        raise ValueError("s must be a 1-D non-decreasing sequence of times >= 0")
    return s


def check_delta_star0(table: TransportTable, delta_star0) -> float:
    """Delta*(0) in (0, d_far] of the table."""
    return float(check_range("delta_star0", delta_star0, 0.0, table.delta_range[1], lo_open=True))


@dataclass(frozen=True)
class Homogeneous:
    """Homogeneous trajectory sampled at ``s``."""

    alpha: float
    s: np.ndarray
    delta_star: np.ndarray
    T_ratio: np.ndarray    # T_H(s)/T_H(0)
    tau: np.ndarray        # collisions per particle since s = 0 (chi times more at finite density)
    t: np.ndarray          # real time in units of l/v0_H(0)
    a2: np.ndarray

    @property
    def delta_T_star(self) -> np.ndarray:
        """(T(s) - T_st)/(100 T_st), the reference curve of the seed's Fig. 3."""
        return delta_T_star(self.alpha, self.delta_star)


def delta_T_star(alpha, delta_star):
    """Delta T* = (T - T_st)/(100 T_st) = ((Delta*_st/Delta*)^2 - 1)/100 (seed Sec. 3, Fig. 3)."""
    d_st = ns.steady_state(alpha).delta_star
    return ((d_st / np.asarray(delta_star)) ** 2 - 1) / 100


def homogeneous(alpha, delta_star0, s, *, rtol=1e-10, table: TransportTable | None = None) -> Homogeneous:
    """Evolve the homogeneous state from Delta*(0) = ``delta_star0`` and sample it at times ``s``."""
    table = table or TransportTable(alpha)
    s = check_s_grid(s)
    y = dense_trajectory(table, delta_star0, s[-1], rtol)(s)
    return Homogeneous(table.alpha, s, y[0], (y[0, 0] / y[0]) ** 2, y[-2], y[-1], y[1])


def dense_trajectory(table: TransportTable, delta_star0, s_max, rtol=1e-10):
    """The augmented state as a callable of s on [0, s_max] (DOP853 dense output, order 7)."""
    d0 = check_delta_star0(table, delta_star0)
    y0 = initial_state(table, d0)
    if s_max == 0:
        return lambda s: np.repeat(y0[:, None], np.size(s), axis=1)
    chi = table.factors.chi
    sol = solve_ivp(lambda _, y: augmented_rhs(table.alpha, d0, y.tolist(), chi), (0.0, s_max), y0,
                    method="DOP853", dense_output=True, rtol=rtol, atol=rtol * 1e-3)
    if not sol.success:
        raise RuntimeError(f"homogeneous evolution failed: {sol.message}")
    return lambda s: sol.sol(s).reshape(N_HOM, -1)
