"""Linear hydrodynamics about the time-dependent homogeneous state, (2.18)–(2.20), (2.26)–(2.27).

Fourier convention (2.17), ``exp(-i k.l)`` so ``grad -> i k``; k along x, so
``w_par = omega_x`` and ``w_perp = omega_y`` (docs/hydrodynamics.md#linear-equations):

    d rho/ds    = -i k w_par                                                    (2.18)
    d w_par/ds  = (zeta*/2 - eta* k^2) w_par - (i k/2)(theta + rho)             (2.27)
    d theta/ds  = -(1 + zeta_1) i k w_par - k^2 (kappa* theta + mu* rho)
                  - zeta* rho - psi theta                                       (2.20)
    d w_perp/ds = lambda_perp(s) w_perp,  lambda_perp = zeta*/2 - eta* k^2      (2.26), (3.2)

The coefficients follow the normal solution at Delta*(s); the modes are integrated together with
the augmented homogeneous system of :mod:`confgas.theory.homogeneous`.
"""

from dataclasses import dataclass

import numpy as np
from scipy.integrate import quad, solve_ivp

from ..params import check_nonnegative, check_range
from . import closed_forms as cf
from . import enskog
from . import normal_solutions as ns
from .homogeneous import N_HOM, augmented_rhs, check_delta_star0, check_s_grid, dense_trajectory, initial_state
from .table import TransportTable

MODE_FIELDS = ("rho", "w_par", "w_perp", "theta")


def directions(k):
    """Unit vectors (k^, z^ x k^) that split a velocity into w_par and w_perp, (2.26)–(2.27);
    k^ = x^ for k = 0."""
    k = np.asarray(k, dtype=float)
    norm = np.hypot(*k)
    par = np.array([1.0, 0.0]) if norm == 0 else k / norm
    return par, np.array([-par[1], par[0]])


def mode_rhs(alpha, d, y_normal, k, modes, factors=None):
    """d/ds of the complex amplitudes (rho, w_par, w_perp, theta) at one instant (Python
    numbers in and out).  ``y_normal``: the six dilute fields, or with ``factors``
    (:class:`~confgas.theory.enskog.DensityFactors`) the eleven of an Enskog table, whose modes are
    those of docs/enskog.md#linear-equations."""
    rho, w_par, w_perp, theta = modes
    if factors is None:
        a2, p, eta, kappa, mu, eps = y_normal
        z = cf.zeta(alpha, d, a2)
        zeta1 = cf.z_coef(alpha, d, a2) * eps
        psi = cf.psi(alpha, d, a2, p)
        lam = z / 2 - eta * k * k
        return [
            -1j * k * w_par,
            lam * w_par - 0.5j * k * (theta + rho),
            lam * w_perp,
            -(1 + zeta1) * 1j * k * w_par - k * k * (kappa * theta + mu * rho) - z * rho - psi * theta,
        ]
    c = enskog.coefficients(alpha, d, y_normal, factors)
    c_n, c_t = c["c_n"], c["c_t"]
    lam = c["zeta"] / 2 - c["eta"] * k * k
    return [
        -1j * k * w_par,
        (lam - c["bulk_viscosity"] * k * k) * w_par - 0.5j * k * (c_t * theta + c_n * rho),
        lam * w_perp,
        -(c["pressure"] + c["zeta1"]) * 1j * k * w_par - k * k * (c["kappa"] * theta + c["mu"] * rho)
        - (1 + factors.beta) * c["zeta"] * rho - c["psi"] * theta,
    ]


@dataclass(frozen=True)
class LinearModes:
    """Solution of the linear equations at wavenumber ``k``, sampled at ``s``."""

    alpha: float
    k: float
    s: np.ndarray
    delta_star: np.ndarray
    T_ratio: np.ndarray
    tau: np.ndarray
    rho: np.ndarray        # complex amplitudes
    w_par: np.ndarray
    w_perp: np.ndarray
    theta: np.ndarray
    lambda_perp: np.ndarray   # (3.2) along the trajectory
    k_perp: np.ndarray        # (3.3) along the trajectory; 0 where zeta* <= 0

    def amplitudes(self) -> np.ndarray:
        """The complex amplitudes as one array (len(s), 4), fields in :data:`MODE_FIELDS` order."""
        return np.stack([getattr(self, f) for f in MODE_FIELDS], axis=-1)


def linear_modes(alpha, delta_star0, k, s, *, rho=0.0, w_par=0.0, w_perp=0.0, theta=0.0, rtol=1e-10,
                 table: TransportTable | None = None) -> LinearModes:
    """Integrate (2.18)–(2.20) from the given initial complex amplitudes and sample at ``s``.

    ``rtol`` is the solver's relative tolerance; amplitudes are rescaled internally so that it is
    relative to the size of the initial perturbation.
    """
    table = table or TransportTable(alpha)
    if table.sonine != 1:   # the mode ODE below carries the first-Sonine eta*, kappa*, mu* itself
        raise ValueError(f"table.sonine = {table.sonine} must be 1 for linear_modes (use shear_mode or the PDE)")
    d0 = check_delta_star0(table, delta_star0)
    k = float(check_nonnegative("k", k))
    s = check_s_grid(s)
    m0 = np.array([rho, w_par, w_perp, theta], dtype=complex)
    scale = np.max(np.abs(m0)) or 1.0
    dense = table.density > 0
    extra = table.normal_state(d0)[ns.N_FIELDS:]   # the Enskog basis fields, carried after the modes
    y0 = np.concatenate([initial_state(table, d0), (m0 / scale).real, (m0 / scale).imag, extra])
    a, f = table.alpha, table.factors
    basis = enskog.EnskogNormalSolution(a) if dense else None
    end = N_HOM + 8

    def rhs(_, y):
        y = y.tolist()
        modes = [complex(re, im) for re, im in zip(y[N_HOM:N_HOM + 4], y[N_HOM + 4:end])]
        hom = augmented_rhs(a, d0, y[:N_HOM], f.chi)
        if not dense:
            dm = mode_rhs(a, y[0], y[1:1 + ns.N_FIELDS], k, modes)
            return np.array(hom + [z.real for z in dm] + [z.imag for z in dm])
        y11 = np.array(y[1:1 + ns.N_FIELDS] + y[end:])
        dm = mode_rhs(a, y[0], y11, k, modes, f)
        d_extra = (f.chi * basis.rhs(a, y[0], y11)[ns.N_FIELDS:]).tolist()
        return np.array(hom + [z.real for z in dm] + [z.imag for z in dm] + d_extra)

    if s[-1] == 0:
        y = np.repeat(y0[:, None], s.size, axis=1)
    else:
        sol = solve_ivp(rhs, (0.0, s[-1]), y0, method="DOP853", t_eval=s, rtol=rtol, atol=rtol * 1e-3)
        if not sol.success:
            raise RuntimeError(f"linear-mode integration failed: {sol.message}")
        y = sol.y
    modes = scale * (y[N_HOM:N_HOM + 4] + 1j * y[N_HOM + 4:end])
    d = y[0]
    if dense:
        c = enskog.coefficients(a, d, np.concatenate([y[1:1 + ns.N_FIELDS], y[end:]]), f)
        z, eta = c["zeta"], c["eta"]
    else:
        a2, eta = y[1], y[3]
        z = cf.zeta(a, d, a2)
    return LinearModes(a, k, s, d, (d0 / d) ** 2, y[N_HOM - 2], *modes, z / 2 - eta * k * k,
                       np.sqrt(np.clip(z, 0.0, None) / (2 * eta)))


@dataclass(frozen=True)
class ModeRates:
    """Rates per unit s of the hydrodynamic modes at one wavenumber with the coefficients frozen at one
    Delta*: the eigenvalues of the generator of (2.18)–(2.20) (exact in a steady state and at
    equilibrium, where Delta* stays; docs/hydrodynamics.md#mode-rates).  A mode decays as exp(rate s)."""

    k: float
    sound: complex    # -Gamma_s + i omega of the sound pair (omega > 0); nan if the pair is overdamped
    heat: float       # the real rate of the heat mode (nan if the sound pair is overdamped)
    shear: float      # lambda_perp, (3.2)
    matrix: np.ndarray   # (4, 4) generator, fields in MODE_FIELDS order

    @property
    def frequency(self) -> float:
        """omega of the sound pair."""
        return self.sound.imag

    @property
    def sound_damping(self) -> float:
        """Gamma_s of the sound pair."""
        return -self.sound.real

    @property
    def heat_damping(self) -> float:
        """Gamma_h of the heat mode."""
        return -self.heat


def mode_rates(alpha, delta_star, k, *, table: TransportTable | None = None) -> ModeRates:
    """The generator of (2.18)–(2.20) at fixed ``delta_star`` (columns: :func:`mode_rhs` of a unit amplitude
    of each field, the equations being linear) and its eigenvalues (:class:`ModeRates`)."""
    table = table or TransportTable(alpha)
    d = float(check_range("delta_star", delta_star, 0.0, table.delta_range[1], lo_open=True))
    k = float(check_nonnegative("k", k))
    y = table.normal_state(d).tolist()
    if table.density == 0:
        y = y[:ns.N_FIELDS]
    factors = table.factors if table.density > 0 else None
    matrix = np.array([mode_rhs(table.alpha, d, y, k, list(unit), factors) for unit in np.eye(4, dtype=complex)]).T
    longitudinal = np.linalg.eigvals(matrix[np.ix_([0, 1, 3], [0, 1, 3])])
    pair = longitudinal[np.abs(longitudinal.imag) > 1e-12 * max(1.0, np.max(np.abs(longitudinal)))]
    if pair.size == 2:
        sound, heat = complex(pair[np.argmax(pair.imag)]), float(np.real(longitudinal[np.argmin(np.abs(
            longitudinal.imag))]))
    else:
        sound, heat = complex(np.nan, np.nan), float("nan")
    return ModeRates(k, sound, heat, float(matrix[2, 2].real), matrix)


def shear_mode(alpha, delta_star0, k, s, w_perp0=1.0, *, table: TransportTable | None = None) -> np.ndarray:
    """Closed form (3.1) of the transverse mode, by quadrature instead of the mode ODE.

    Since ``zeta*/2 ds = d ln Delta*``, (3.1)–(3.2) give
    ``w_perp(s) = w_perp(0) (Delta*(s)/Delta*(0)) exp(-k^2 int_0^s eta*(Delta*(s')) ds')``:
    the factor Delta*(s)/Delta*(0) = v0_H(0)/v0_H(s) is the rescaling of a constant velocity.
    Delta*(s) comes from the homogeneous trajectory and eta* from the table (not from the ODE).
    """
    table = table or TransportTable(alpha)
    s = check_s_grid(s)
    k = float(check_nonnegative("k", k))
    traj = dense_trajectory(table, delta_star0, s[-1], rtol=1e-12)
    edges = np.concatenate([[0.0], s])
    pieces = [quad(lambda x: table(traj(x)[0, 0]).eta, a, b, epsabs=1e-12, epsrel=1e-11, limit=200)[0]
              for a, b in zip(edges[:-1], edges[1:])]
    return w_perp0 * traj(s)[0] / delta_star0 * np.exp(-k * k * np.cumsum(pieces))


def k_perp(alpha, delta_star, *, table: TransportTable | None = None):
    """Marginal wavenumber of the shear mode, (3.3); 0 on the heating branch (no growing band)."""
    return (table or TransportTable(alpha))(delta_star).k_perp
