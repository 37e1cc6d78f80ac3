"""IMEX Runge–Kutta solver ``"imex"`` for :class:`~confgas.pde.model.ConfinedGasPDE` (py-pde solver).

Split ``du/ds = L(s) (u - u_H) + [F(u, s) - L(s) (u - u_H)]``: ``L(s)`` is the linearisation
about the homogeneous state u_H = (1, 0, 0, 1/2), diagonal in Fourier space with a 4x4 block per
wavevector (EQ §6, (2.18)–(2.20), written for the conservative variables and with the
discretisation's own symbols), treated implicitly; the nonlinear remainder is explicit.  The
coefficients of L are evaluated at Delta*_H of each stage.  Schemes: ARS(2,2,2) (order 2) and
ARS(4,4,3) (order 3) of Ascher, Ruuth & Spiteri, Appl. Numer. Math. 25, 151 (1997); both are
stiffly accurate (the step is the last stage).  ``adaptive=True`` uses py-pde's step-doubling
error estimate (absolute max-norm, the fields are O(1)) and its step-size controller.
"""

import numpy as np
import scipy.fft as sfft
from pde.solvers.base import AdaptiveSolverBase

_G = 1 - 1 / np.sqrt(2)
_D = 1 - 1 / (2 * _G)
TABLEAUX = {   # (A implicit, A explicit, c); the first stage is explicit in both
    "ars222": (np.array([[0, 0, 0], [0, _G, 0], [0, 1 - _G, _G]]),
               np.array([[0, 0, 0], [_G, 0, 0], [_D, 1 - _D, 0]]),
               np.array([0, _G, 1])),
    "ars443": (np.array([[0, 0, 0, 0, 0], [0, 1 / 2, 0, 0, 0], [0, 1 / 6, 1 / 2, 0, 0],
                         [0, -1 / 2, 1 / 2, 1 / 2, 0], [0, 3 / 2, -3 / 2, 1 / 2, 1 / 2]]),
               np.array([[0, 0, 0, 0, 0], [1 / 2, 0, 0, 0, 0], [11 / 18, 1 / 18, 0, 0, 0],
                         [5 / 6, -5 / 6, 1 / 2, 0, 0], [1 / 4, 7 / 4, 3 / 4, -7 / 4, 0]]),
               np.array([0, 1 / 2, 2 / 3, 1 / 2, 1])),
}
U_H = np.array([1.0, 0.0, 0.0, 0.5])
_Q = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0.5, 0, 0, 0.5]])   # conservative = Q primitive
_Q_INV = np.linalg.inv(_Q)


def linear_blocks(gx, gy, lap, c):
    """L per wavevector, shape (nx, ny//2+1, 4, 4), acting on the Fourier coefficients of
    (dN, dM_x, dM_y, dE); ``c`` holds zeta, eta, kappa, mu, zeta1, psi at Delta*_H."""
    z, eta, kap, mu, z1, psi = (c[f] for f in ("zeta", "eta", "kappa", "mu", "zeta1", "psi"))
    lp = np.zeros(gx.shape + (4, 4), dtype=complex)       # primitive basis (rho, w_x, w_y, theta)
    lp[..., 0, 1], lp[..., 0, 2] = -gx, -gy                                        # (2.18)
    lp[..., 1, 0] = lp[..., 1, 3] = -gx / 2                                         # (2.19)
    lp[..., 2, 0] = lp[..., 2, 3] = -gy / 2
    lp[..., 1, 1] = lp[..., 2, 2] = z / 2 + eta * lap
    lp[..., 3, 0] = mu * lap - z                                                    # (2.20)
    lp[..., 3, 1], lp[..., 3, 2] = -(1 + z1) * gx, -(1 + z1) * gy
    lp[..., 3, 3] = kap * lap - psi
    return _Q @ lp @ _Q_INV


class IMEXSolver(AdaptiveSolverBase):
    """Implicit–explicit Runge–Kutta (ARS family) for :class:`ConfinedGasPDE`.

    Args:
        pde: the :class:`~confgas.pde.model.ConfinedGasPDE`.
        backend: only ``"numpy"`` (the RHS kernels are compiled by themselves).
        adaptive: adapt the step (step doubling) to ``tolerance``.
        tolerance: absolute error per step for adaptive stepping.
        scheme: ``"ars443"`` (default) or ``"ars222"``.
    """

    name = "imex"

    def __init__(self, pde, *, backend="numpy", adaptive=False, tolerance=1e-4, scheme="ars443"):
        if scheme not in TABLEAUX:
            raise ValueError(f"scheme = {scheme!r} must be one of {sorted(TABLEAUX)}")
        super().__init__(pde, backend="numpy", adaptive=adaptive, tolerance=tolerance)
        self.scheme = scheme
        self.info["scheme"] = scheme

    def _make_single_step_variable_dt(self, state):
        grid = state.grid
        shape = tuple(grid.shape)
        rhs = self.pde.make_rhs(grid)
        gx, gy, lap = self.pde.symbols(grid)
        mask = self.pde.dealias_mask(grid)[..., None, None]
        a_im, a_ex, c = TABLEAUX[self.scheme]
        u_h = U_H[:, None, None]
        eye = np.eye(4)

        def fft(f):
            return np.moveaxis(sfft.rfft2(f, axes=(-2, -1)), 0, -1)[..., None]   # (..., 4, 1)

        def ifft(f_hat):
            return sfft.irfft2(np.moveaxis(f_hat[..., 0], -1, 0), s=shape, axes=(-2, -1))

        def step(u, t, dt):
            x0 = fft(u - u_h) * mask
            impl, expl = [], []
            for i in range(len(c)):
                r = x0.copy()
                for j in range(i):
                    r += dt * (a_ex[i, j] * expl[j] + a_im[i, j] * impl[j])
                t_i = t + c[i] * dt
                lin = linear_blocks(gx, gy, lap, self.pde.homogeneous_rates(t_i))
                x = np.linalg.solve(eye - dt * a_im[i, i] * lin, r) if a_im[i, i] else r
                if i == len(c) - 1:
                    return u_h + ifft(x)
                impl.append(lin @ x)
                expl.append(fft(rhs(u_h + ifft(x), t_i)) - impl[-1])
            raise AssertionError("unreachable")

        return step

    def _make_single_step_fixed_dt(self, state, dt):
        step = self._make_single_step_variable_dt(state)

        def single_step(state_data, t):
            return step(state_data, t, dt)

        return single_step
