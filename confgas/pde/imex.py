"""IMEX Runge–Kutta solver ``"imex"`` for :class:`~confgas.pde.model.ConfinedGasPDE` (py-pde solver).

Split ``du/ds = L(s) (u - u_H) + [F(u, s) - L(s) (u - u_H)]``: ``L(s)`` is the linearisation
about the homogeneous state u_H = (1, 0, 0, 1/2), diagonal in Fourier space with a 4x4 block per
wavevector (EQ §6, (2.18)–(2.20), written for the conservative variables and with the
discretisation's own symbols, including the FD pressure-coupling term), treated implicitly; the
nonlinear remainder is explicit.  The coefficients of L are evaluated at Delta*_H of each stage.
Schemes: ARS(2,2,2) (order 2) and ARS(4,4,3) (order 3) of Ascher, Ruuth & Spiteri, Appl. Numer.
Math. 25, 151 (1997); both are stiffly accurate (the step is the last stage).
``adaptive=True`` uses py-pde's step-doubling error estimate (absolute max-norm, the fields are
O(1)) and its step-size controller.
"""

import numpy as np
import scipy.fft as sfft
from numba import njit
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


@njit(cache=True)
def _primitive_block(gx, gy, lap, pc, c, a):
    """L in the primitive basis (rho, w_x, w_y, theta) at one wavevector, (2.18)–(2.20) plus the
    discretisation's pressure-coupling term ``pc (rho + theta)/2`` in d rho/ds (zero if
    spectral, :func:`confgas.pde.fd.symbols`); ``c`` = (zeta, eta, kappa, mu, zeta1, psi) at
    Delta*_H."""
    z, eta, kap, mu, z1, psi = c[0], c[1], c[2], c[3], c[4], c[5]
    a[:, :] = 0.0
    a[0, 0] = a[0, 3] = 0.5 * pc
    a[0, 1], a[0, 2] = -gx, -gy
    a[1, 0] = a[1, 3] = -0.5 * gx
    a[2, 0] = a[2, 3] = -0.5 * gy
    a[1, 1] = a[2, 2] = 0.5 * z + eta * lap
    a[3, 0] = mu * lap - z
    a[3, 1], a[3, 2] = -(1 + z1) * gx, -(1 + z1) * gy
    a[3, 3] = kap * lap - psi


@njit(cache=True)
def implicit_stage(r, gx, gy, lap, pc, mask, c, gamma, x, lx):
    """Per wavevector: x = (I - gamma L)^-1 r and lx = L x, for the Fourier coefficients
    ``r`` (4, nx, ny//2+1) of the conservative deviations (dN, dM_x, dM_y, dE = (rho+theta)/2)."""
    a = np.empty((4, 4), dtype=np.complex128)
    m = np.empty((4, 5), dtype=np.complex128)
    for i in range(r.shape[1]):
        for j in range(r.shape[2]):
            if mask[i, j] == 0.0:
                x[:, i, j] = 0.0
                lx[:, i, j] = 0.0
                continue
            _primitive_block(gx[i, j], gy[i, j], lap[i, j], pc[i, j], c, a)
            # primitive right-hand side: rho = dN, w = dM, theta = 2 dE - dN
            m[0, 4], m[1, 4], m[2, 4], m[3, 4] = r[0, i, j], r[1, i, j], r[2, i, j], 2 * r[3, i, j] - r[0, i, j]
            for p in range(4):
                for q in range(4):
                    m[p, q] = (1.0 if p == q else 0.0) - gamma * a[p, q]
            for col in range(4):              # Gaussian elimination, partial pivoting
                piv = col
                for p in range(col + 1, 4):
                    if abs(m[p, col]) > abs(m[piv, col]):
                        piv = p
                if piv != col:
                    for q in range(5):
                        m[col, q], m[piv, q] = m[piv, q], m[col, q]
                for p in range(col + 1, 4):
                    f = m[p, col] / m[col, col]
                    for q in range(col, 5):
                        m[p, q] -= f * m[col, q]
            for p in range(3, -1, -1):
                acc = m[p, 4]
                for q in range(p + 1, 4):
                    acc -= m[p, q] * m[q, 4]
                m[p, 4] = acc / m[p, p]
            ap = np.zeros(4, dtype=np.complex128)
            for p in range(4):
                for q in range(4):
                    ap[p] += a[p, q] * m[q, 4]
            x[0, i, j], x[1, i, j], x[2, i, j] = m[0, 4], m[1, 4], m[2, 4]
            x[3, i, j] = 0.5 * (m[0, 4] + m[3, 4])
            lx[0, i, j], lx[1, i, j], lx[2, i, j] = ap[0], ap[1], ap[2]
            lx[3, i, j] = 0.5 * (ap[0] + ap[3])


def operator_symbols(pde, grid):
    """(gx, gy, lap, pc, mask) of ``pde``'s discretisation on ``grid`` as :func:`implicit_stage`
    takes them."""
    return tuple(np.ascontiguousarray(v, dtype=d) for v, d in
                 zip((*pde.symbols(grid), pde.dealias_mask(grid)), (complex, complex, float, float, float)))


def operator_rates(pde, s):
    """The coefficients ``c`` of :func:`_primitive_block` at Delta*_H(s)."""
    rates = pde.homogeneous_rates(s)
    return np.array([rates[f] for f in ("zeta", "eta", "kappa", "mu", "zeta1", "psi")])


class IMEXSolver(AdaptiveSolverBase):
    """Implicit–explicit Runge–Kutta (ARS family) for :class:`ConfinedGasPDE`.

    Args:
        pde: the :class:`~confgas.pde.model.ConfinedGasPDE`.
        backend: only ``"numpy"`` (the RHS kernels are compiled by themselves).
        adaptive: adapt the step (step doubling) to ``tolerance``.
        tolerance: absolute error per step for adaptive stepping.
        tableau: ``"ars443"`` (default) or ``"ars222"``.
    """

    name = "imex"

    def __init__(self, pde, *, backend="numpy", adaptive=False, tolerance=1e-4, tableau="ars443"):
        if tableau not in TABLEAUX:
            raise ValueError(f"tableau = {tableau!r} must be one of {sorted(TABLEAUX)}")
        super().__init__(pde, backend="numpy", adaptive=adaptive, tolerance=tolerance)
        self.tableau = tableau
        self.info["tableau"] = tableau

    def _make_single_step_variable_dt(self, state):
        grid = state.grid
        shape = tuple(grid.shape)
        rhs = self.pde.make_rhs(grid)
        symbols = operator_symbols(self.pde, grid)
        a_im, a_ex, c = TABLEAUX[self.tableau]
        u_h = U_H[:, None, None]

        def fft(f):
            return sfft.rfft2(f, axes=(-2, -1))

        def ifft(f_hat):
            return sfft.irfft2(f_hat, s=shape, axes=(-2, -1))

        def step(u, t, dt):
            x0 = fft(u - u_h)
            impl, expl = [], []
            for i in range(len(c)):
                r = x0 + dt * sum(a_ex[i, j] * expl[j] + a_im[i, j] * impl[j] for j in range(i))
                x, lx = np.empty_like(r), np.empty_like(r)
                implicit_stage(r, *symbols, operator_rates(self.pde, t + c[i] * dt), dt * a_im[i, i], x, lx)
                if i < len(c) - 1:      # the last stage is the step (stiffly accurate)
                    impl.append(lx)
                    expl.append(fft(rhs(u_h + ifft(x), t + c[i] * dt)) - lx)
            return u_h + ifft(x)

        return step

    def _make_single_step_fixed_dt(self, state, dt):
        step = self._make_single_step_variable_dt(state)

        def single_step(state_data, t):
            return step(state_data, t, dt)

        return single_step
