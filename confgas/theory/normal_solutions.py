"""Normal solutions: a2, da2/dDelta*, eta*, kappa*, mu*, eps as functions of Delta*
(docs/theory.md#transport-coefficients, docs/theory.md#normal-solutions).

Each coefficient ``Y`` obeys ``dY/ds = G(Delta*, Y)`` along the homogeneous trajectory
``dDelta*/ds = zeta* Delta*/2``.  The state vector, in this order, is

    Y = (a2, p, eta, kappa, mu, eps),     p = da2/dDelta*,

where ``p`` obeys the differentiated a2 equation (docs/theory.md#normal-solutions) and ``eps`` is the scalar
Chapman–Enskog amplitude with ``zeta_1 = Z eps`` (docs/theory.md#euler-coefficient-zeta1).  The normal solution is

* on the cooling branch ``0 < Delta* < Delta*_st``: the solution regular at Delta* = 0 (the unstable
  manifold of the HCS saddle), integrated forward in time from Delta* = ``D_START``;
* on the heating branch ``Delta* > Delta*_st``: the pull-back solution started at ``d_far``
  (default ``D_FAR`` = 2, docs/theory.md#normal-solutions convention) from the roots of the right-hand sides,
  integrated forward in time (decreasing Delta*).

Time is reparametrised per branch by a variable ``x(Delta*)`` whose rate ``dx/ds`` stays finite
and non-zero at both ends of the branch (see :class:`Branch`), so the solver sees a regular,
autonomous ODE and samples it on a uniform ``x`` grid.
"""

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from . import closed_forms as cf

FIELDS = ("a2", "p", "eta", "kappa", "mu", "eps")
N_FIELDS = len(FIELDS)
D_FAR = 2.0       # start of the heating branch, the seed's convention (docs/theory.md#normal-solutions)
D_START = 1e-12   # start of the cooling branch; below it Y = Y_HCS + Delta* Y1 (error O(D_START^2))
GAP = 1e-10       # |Delta* - Delta*_st| < GAP * Delta*_st is the steady state itself


def rhs_s(alpha, d, y):
    """G(Delta*, Y) = dY/ds for the state ``y = (a2, p, eta, kappa, mu, eps)`` (docs/theory.md#transport-equations,
    docs/theory.md#euler-coefficient-zeta1, docs/theory.md#normal-solutions).

    ``y`` may be a sequence of floats (returns a list: the fast scalar path of the ODE solvers)
    or an array with the fields along axis 0 (returns an array).
    """
    a2, p, eta, kappa, mu, eps = y
    z = cf.zeta(alpha, d, a2)
    dz = cf.dzeta_total(alpha, d, a2, p)
    nk = cf.nu_kappa(alpha, d, a2)
    zz = cf.z_coef(alpha, d, a2)
    out = [
        cf.sonine_rate(alpha, d, a2),
        cf.sonine_rate_d(alpha, d, a2) + cf.sonine_rate_a(alpha, d) * p - 0.5 * (z + d * dz) * p,
        0.5 - (cf.nu_eta(alpha, d, a2) - z / 2) * eta,
        1 + 2 * a2 - d * p / 2 - (nk + d * dz / 2 - 2 * z) * kappa,
        a2 - (cf.nu_mu(alpha, d, a2) - 1.5 * z) * mu + z * kappa,
        0.5 * (3 * z - cf.lam_coef(alpha, d, a2) + 4 * zz * (1 + a2) - zz * d * p) * eps - d * p / 2,
    ]
    return np.array(out) if isinstance(y, np.ndarray) else out


def fixed_point(alpha, d, a2, p):
    """(eta, kappa, mu, eps) that zero their right-hand sides at given (Delta*, a2, p),
    docs/theory.md#limiting-values."""
    z = cf.zeta(alpha, d, a2)
    zz = cf.z_coef(alpha, d, a2)
    eta = 1 / (2 * (cf.nu_eta(alpha, d, a2) - z / 2))
    kappa = (1 + 2 * a2 - d * p / 2) / (cf.nu_kappa(alpha, d, a2) + d * cf.dzeta_total(alpha, d, a2, p) / 2 - 2 * z)
    mu = (a2 + z * kappa) / (cf.nu_mu(alpha, d, a2) - 1.5 * z)
    eps = (d * p / 2) / (0.5 * (3 * z - cf.lam_coef(alpha, d, a2) + 4 * zz * (1 + a2) - zz * d * p))
    return np.array([a2, p, eta, kappa, mu, eps])


@dataclass(frozen=True)
class SteadyState:
    """The homogeneous steady state: joint root of zeta* = 0 and F = 0 (docs/theory.md#homogeneous-state,
    docs/theory.md#sonine-coefficient-a2).

    ``delta_star = 0`` for elastic disks (alpha = 1): the gas heats for ever, T -> infinity.
    ``y`` holds the normal-solution values (a2, p, eta, kappa, mu, eps) there (docs/theory.md#limiting-values).
    """

    alpha: float
    delta_star: float
    y: np.ndarray

    @property
    def a2(self) -> float:
        return float(self.y[0])

    @property
    def temperature_ratio_factor(self) -> float:
        """T_st / (m Delta^2 / 2) = 1/Delta*_st^2 (infinite for alpha = 1)."""
        return np.inf if self.delta_star == 0 else 1 / self.delta_star**2


def steady_state(alpha: float) -> SteadyState:
    """Solve zeta*(D, a2) = F(D, a2) = 0 and evaluate every coefficient there (docs/theory.md#sonine-coefficient-a2,
    docs/theory.md#limiting-values)."""
    if alpha == 1.0:
        return SteadyState(alpha, 0.0, hcs_point(alpha))
    d = brentq(lambda d: cf.zeta(alpha, d, cf.a2_quasi_steady(alpha, d)), 0.0, 2 * cf.delta_st_gaussian(alpha) + 1,
               xtol=1e-16, rtol=4 * np.finfo(float).eps)
    a2 = cf.a2_quasi_steady(alpha, d)
    # p_st: root of smaller modulus of (D zeta_a/2) p^2 + (D zeta_D/2 - F_a) p - F_D = 0
    # (docs/theory.md#sonine-coefficient-a2)
    qa = d * cf.zeta_a(alpha, d) / 2
    qb = d * cf.zeta_d(alpha, d, a2) / 2 - cf.sonine_rate_a(alpha, d)
    qc = -cf.sonine_rate_d(alpha, d, a2)
    p = 2 * qc / (-qb - np.sign(qb) * np.sqrt(qb * qb - 4 * qa * qc))   # stable small root
    return SteadyState(alpha, float(d), fixed_point(alpha, d, a2, p))


def hcs_point(alpha: float) -> np.ndarray:
    """Normal-solution values at Delta* -> 0 (docs/theory.md#limiting-values); for alpha = 1 the elastic values."""
    a2 = cf.a2_hcs(alpha)
    z0 = cf.zeta(alpha, 0.0, a2)
    p = cf.sonine_rate_d(alpha, 0.0, a2) / (z0 / 2 - cf.sonine_rate_a(alpha, 0.0))
    return fixed_point(alpha, 0.0, a2, p)


def hcs_slope(alpha: float, y0: np.ndarray, rhs=rhs_s) -> np.ndarray:
    """Y1 = dY/dDelta* at Delta* = 0: Y1 = (zeta*_0/2 - J)^-1 dG/dDelta* (docs/theory.md#normal-solutions).

    J and dG/dDelta* by central differences (step 1e-6: error ~1e-12, and Y1 only matters for
    Delta* < D_START where it contributes < 1e-12 anyway).  ``rhs`` is G (default :func:`rhs_s`;
    any state that starts with ``a2``).
    """
    h, n = 1e-6, len(y0)
    jac = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        jac[:, j] = (rhs(alpha, 0.0, y0 + e) - rhs(alpha, 0.0, y0 - e)) / (2 * h)
    g_d = (rhs(alpha, h, y0) - rhs(alpha, -h, y0)) / (2 * h)
    z0 = cf.zeta(alpha, 0.0, y0[0])
    return np.linalg.solve(z0 / 2 * np.eye(n) - jac, g_d)


@dataclass(frozen=True)
class Branch:
    """One branch of the normal solution and its time variable x(Delta*).

    cooling (``sign = -1``): ``x = ln(D/(D_st - D))``, increasing in time;
    heating (``sign = +1``): ``x = ln(D - D_st)``, decreasing in time.
    In both, ``dx/ds`` tends to finite non-zero limits at the ends (zeta*_0/2 at D -> 0, the slow
    rate -lambda_slow at D_st), so the ODE in x is regular.
    """

    sign: int
    d_st: float
    # G(alpha, Delta*, Y) of a state that starts with a2 (default: docs/theory.md#normal-solutions's six fields)
    rhs: Callable = rhs_s

    def delta(self, x):
        """Delta*(x)."""
        return self.d_st / (1 + np.exp(-x)) if self.sign < 0 else self.d_st + np.exp(x)

    def x_of(self, d):
        """x(Delta*)."""
        return np.log(d / (self.d_st - d)) if self.sign < 0 else np.log(d - self.d_st)

    def rate(self, alpha, x, a2):
        """dx/ds at x (computed from x to keep D_st - D accurate near the steady state)."""
        d = self.delta(x)
        z = cf.zeta(alpha, d, a2)
        if self.sign < 0:
            return z / 2 * (1 + np.exp(x))          # (zeta/2) D_st/(D_st - D)
        return z * d / 2 * np.exp(-x)               # zeta D / (2 (D - D_st))

    def rhs_x(self, alpha, x, y):
        """dY/dx = G / (dx/ds) (``y`` an array, fields along axis 0)."""
        return self.rhs(alpha, self.delta(x), y) / self.rate(alpha, x, y[0])


def solve_branch(alpha, branch: Branch, y_start, x_start, x_values, rtol=1e-12, atol=1e-14):
    """Integrate the branch ODE from ``x_start`` and return Y and dY/dx at ``x_values``.

    ``x_values`` must be ordered in the time direction.  LSODA switches between Adams and BDF,
    so the stiff near-elastic cases (rates up to ~1e3 times the slow rate) stay cheap.
    """
    span = (x_start, x_values[-1])
    sol = solve_ivp(lambda x, y: branch.rhs_x(alpha, x, y), span, y_start, method="LSODA",
                    t_eval=x_values, rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"normal-solution integration failed at alpha={alpha}: {sol.message}")
    y = sol.y
    dy = branch.rhs_x(alpha, x_values, y)
    return y, dy, sol.nfev


def far_start(alpha, d_far):
    """Initial state at Delta* = d_far on the heating branch: F = 0, p = 0 and the roots of the
    transport equations (docs/theory.md#normal-solutions convention)."""
    return fixed_point(alpha, d_far, cf.a2_quasi_steady(alpha, d_far), 0.0)
