"""The homogeneous reference state Delta*_H(s) that the scaled PDE fields are measured against.

The fields are scaled by the time-dependent homogeneous state (seed (2.12)–(2.16)), so the PDE
needs Delta*_H(s), which obeys ``d ln Delta*_H/ds = chi zeta*(Delta*_H, a2(Delta*_H))/2``
(docs/theory.md#homogeneous-state; chi = 1 dilute, the contact value of the mean density in Enskog's gas,
docs/enskog.md#homogeneous-state), and
``T_H(s)/T_H(0) = (Delta*_H(0)/Delta*_H(s))^2``.  The ODE is independent of the fields, so it is
integrated once (classical RK4 in ``ln Delta*`` on a uniform grid of step ``H_REF``, with the same
table lookups the PDE uses) and evaluated by cubic Hermite interpolation with the exact slopes.
The error of both steps is < 1e-11 relative for every alpha and Delta*(0) the table covers.

This is deliberately not :func:`confgas.theory.homogeneous`, which integrates the augmented system
(Delta* with the normal-solution ODEs) for a trajectory independent of the table: the PDE needs
the table's own zeta*, the one its local coefficients use, so that the homogeneous state is an
exact fixed point of every discretisation (the two agree to the table's interpolation error,
``tests/pde/test_pde_homogeneous.py``).
"""

import math

import numpy as np
from numba import njit

from ..errors import UnphysicalStateError
from ..params import check_positive
from ..theory import lookup

H_REF = 5e-3   # RK4 step in s; local error ~ (H_REF * rate)^5, rates |zeta*/2| <~ 3


@njit(cache=True)
def reference_rate(d_h, kd, chi):
    """zeta*_H = chi zeta*(Delta*_H, a2(Delta*_H)), the cooling rate of the reference; NaN outside the table."""
    c = np.empty(lookup.N_COEFF)
    status = lookup.coefficients(kd[0], kd[1], kd[2], kd[3], kd[4], kd[5], d_h, c)
    return chi * c[2] if status == lookup.OK else math.nan


@njit(cache=True)
def _integrate(kd, chi, x0, h, n, x, r):
    """RK4 for x = ln Delta*_H on the grid s_i = i h (d x/ds = zeta*_H/2); fills x[:n] and the rates r[:n]."""
    x[0] = x0
    r[0] = 0.5 * reference_rate(math.exp(x0), kd, chi)
    for i in range(n - 1):
        k1 = r[i]
        k2 = 0.5 * reference_rate(math.exp(x[i] + 0.5 * h * k1), kd, chi)
        k3 = 0.5 * reference_rate(math.exp(x[i] + 0.5 * h * k2), kd, chi)
        k4 = 0.5 * reference_rate(math.exp(x[i] + h * k3), kd, chi)
        x[i + 1] = x[i] + h * (k1 + 2 * k2 + 2 * k3 + k4) / 6
        r[i + 1] = 0.5 * reference_rate(math.exp(x[i + 1]), kd, chi)


@njit(cache=True)
def delta_h(ref_x, ref_r, h, s):
    """Delta*_H(s) from the tabulated ln Delta*_H and its rates (cubic Hermite interpolation,
    :func:`confgas.theory.lookup.hermite`); NaN beyond the table."""
    n = ref_x.shape[0]
    if not (0.0 <= s <= (n - 1) * h * (1.0 + 1e-12)):
        return math.nan
    out = np.empty(1)
    lookup.hermite(s, 0.0, h, ref_x.reshape((n, 1)), ref_r.reshape((n, 1)), out)
    return math.exp(out[0])


class Reference:
    """Homogeneous reference trajectory Delta*_H(s), s in [0, s_max] (extended on demand).

    Args:
        table: :class:`confgas.theory.TransportTable` of the run's alpha.
        delta_star0: Delta*_H(0).
        s_max: initial extent of the trajectory.
    """

    def __init__(self, table, delta_star0, s_max=1.0):
        self.table = table
        self.delta_star0 = float(check_positive("delta_star0", delta_star0))
        self.h = H_REF
        self.x = np.zeros(0)
        self.r = np.zeros(0)
        self.extend(s_max)

    @property
    def s_max(self) -> float:
        return (len(self.x) - 1) * self.h

    def extend(self, s_max: float) -> None:
        """Make sure the trajectory reaches ``s_max`` (recomputed from s = 0, so it is
        independent of the order of calls)."""
        n = int(math.ceil(float(s_max) / self.h)) + 2
        if n <= len(self.x):
            return
        x, r = np.empty(n), np.empty(n)
        _integrate(self.table.kernel_data, self.table.factors.chi, math.log(self.delta_star0), self.h, n, x, r)
        bad = np.flatnonzero(~np.isfinite(r))
        if bad.size:
            raise UnphysicalStateError("the homogeneous reference Delta*_H left the transport table",
                                       time=bad[0] * self.h, where="homogeneous reference")
        self.x, self.r = x, r

    def delta_star(self, s):
        """Delta*_H at the times ``s`` (array or float)."""
        s_arr = np.asarray(s, dtype=float)
        out = np.array([delta_h(self.x, self.r, self.h, v) for v in s_arr.ravel()]).reshape(s_arr.shape)
        return float(out) if out.ndim == 0 else out

    def rates(self, s):
        """(Delta*_H, zeta*_H) at the time ``s`` (float): what every right-hand side is evaluated with."""
        d_h = delta_h(self.x, self.r, self.h, s)
        return d_h, reference_rate(d_h, self.table.kernel_data, self.table.factors.chi)

    def temperature_ratio(self, s):
        """T_H(s)/T_H(0) = (Delta*_H(0)/Delta*_H(s))^2 (docs/theory.md#homogeneous-state)."""
        return (self.delta_star0 / np.asarray(self.delta_star(s))) ** 2
