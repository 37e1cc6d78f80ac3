"""High-order shock-capturing scheme (``"weno"``): WENO5-Z interpolation, HLLC flux, fourth-order
dissipative fluxes and a positivity-preserving flux limiter, on a periodic Cartesian grid.

Finite-difference form (the "alternative formulation" of finite-difference WENO; Jiang, Shu &
Zhang, SIAM J. Sci. Comput. 35, A1137 (2013)): the state is the point values of ``(N, M, E)`` at
the cell centres and ``du/ds = -sum_a (G_{a,i+1/2} - G_{a,i-1/2})/h_a + S`` with the face flux

    G_{i+1/2} = F_{i+1/2} - (F_{i-1/2} - 2 F_{i+1/2} + F_{i+3/2})/24,

``F`` the flux at the face centre: the difference of ``G`` is ``dF/dx`` to O(h^4) (the bracket is
the h^2/24 F'' term of the Shu–Osher flux function).  ``F`` is

* Euler part: HLLC (Toro, Spruce & Speares 1994; wave speeds of Davis) between the left and right
  face states of the primitive fields ``(N, omega_x, omega_y, T~)``, interpolated from the cell
  values by fifth-order WENO-Z (Borges et al., J. Comput. Phys. 227, 3191 (2008); weights
  ``d_k (1 + (tau5/(beta_k + eps))^2)`` on the three-point interpolants of the point values).
  Gamma = 2 and the sound speed c = sqrt(T~) as in :mod:`.fv`.  A face state whose N or T~ falls
  below ``FACE_FLOOR`` of its upwind cell's is scaled toward that cell's state (Zhang–Shu linear
  scaling), so the Riemann solver only sees positive states.
* dissipative part: :func:`confgas.pde.equations.flux` with fourth-order face values
  ``(-1, 9, 9, -1)/16`` of omega and of the transport prefactors, normal derivatives
  ``(1, -27, 27, -1)/(24 h)`` (compact enough to damp checkerboards: symbol 56/(24 h) at k h = pi)
  and tangential ones from the cells' fourth-order central derivatives interpolated to the face.
  A prefactor interpolated below half its two neighbours' minimum (a steep cluster edge) takes
  their mean instead, so no face has negative viscosity or conductivity.
* the zeta_1 source uses the fourth-order central div omega.

So the scheme is fourth order in smooth flow (fifth in the Euler part's interpolation); at shocks
the WENO weights fall back to the smoothest stencil.  Sum N is conserved to round-off, sum M
changes only by (zeta*_H/2) sum M (a difference of face fluxes, like :mod:`.fd`).

Positivity (Hu, Adams & Shu, J. Comput. Phys. 242, 169 (2013)).  :func:`positive_euler_step` is
the forward-Euler step ``u + dt du/ds`` with every face flux replaced by
``G_L + theta (G - G_L)``, ``G_L`` the first-order Rusanov flux of the two cell states
(:func:`confgas.pde.fv.rusanov`), theta in [0, 1] the largest that keeps N and the internal energy
``E - |M|^2/(2N)`` above ``EPS`` (or above their values at theta = 0 if smaller) in both cells'
parts of the convex splitting (per cell; the weights may differ between cells)

    u + dt du/ds = sum_{x faces} W_x [u -+ (dt/(W_x h_x)) G_face] + sum_{y faces} W_y [...]
                   + W_S [u + (dt/W_S) S],      2 W_x + 2 W_y + W_S = 1.

A part is admissible at theta = 0 if ``dt s_face/h_a <= W_a`` (``s_face`` the Rusanov speed
max(|omega_a| + sqrt(T~)) of the face's two cells): it is then a convex combination of ``u`` and
``u -+ F(u)/s_face``, which are admissible; the source part is if ``dt/W_S <= source_step``
(:func:`source_step`: the root of a concave quadratic in dt).  So with ``r_x`` the largest
``s_face/h_x`` of the cell's two x faces, ``r_y`` likewise and ``r_S = 1/source_step``, weights
``W = dt r + (1 - dt R)/5`` exist when the time-step condition

    dt R <= 1,     R = 2 r_x + 2 r_y + r_S     (in every cell)

holds (Zhang & Shu, J. Comput. Phys. 229, 8918 (2010), with local weights; fixed weights 1/5
would ask for dt max(r_x, r_y, r_S) <= 1/5 instead, up to 2.5x less for a flow along one
axis).  The limited parts are then admissible, and so is their convex combination: N > 0 and
T~ > 0 after the step.  The SSP Runge–Kutta solvers of :mod:`.ssp` are convex combinations of
such steps, so their steps keep the property under the same condition.
"""

import math

import numpy as np
from numba import njit

from . import equations as eq
from . import fd, fv
from .schemes import Discretisation, register

EPS_WENO = 1e-40     # WENO-Z epsilon (Borges et al.)
FACE_FLOOR = 0.1     # face N, T~ kept >= this fraction of the upwind cell's
EPS = 1e-13          # floor of N and of the internal energy kept by the flux limiter
DIFFUSION_NUMBER = 0.15   # dt <= DIFFUSION_NUMBER h^2 / max(nu, chi) (diffusive_time): the fourth-order
                          # viscous operator's largest eigenvalue is ~12.7 nu/h^2 (2D), SSP-RK3 is stable
                          # to 2.51 on the negative axis: 2.51/12.7 = 0.2, with a margin
STEP_TOO_LARGE = -2  # status of positive_euler_step when dt violates the time-step condition
BISECTIONS = 50      # of the limiter's theta (the admissible set is convex: an interval [0, theta*])
ALL, EULER, DISSIPATIVE = 0, 1, 2   # parts of du/ds: all; Euler fluxes and sources; dissipative fluxes


@njit(cache=True)
def weno5z(a, b, c, d, e):
    """WENO-Z interpolation at the face between the point values ``c`` and ``d`` from the five
    values ``a .. e`` (upwind side ``c``); linear weights (1, 10, 5)/16 give the fifth-order
    interpolant (3, -20, 90, 60, -5)/128."""
    p0 = (3.0 * a - 10.0 * b + 15.0 * c) / 8.0
    p1 = (-b + 6.0 * c + 3.0 * d) / 8.0
    p2 = (3.0 * c + 6.0 * d - e) / 8.0
    b0 = 13.0 / 12.0 * (a - 2.0 * b + c) ** 2 + 0.25 * (a - 4.0 * b + 3.0 * c) ** 2
    b1 = 13.0 / 12.0 * (b - 2.0 * c + d) ** 2 + 0.25 * (b - d) ** 2
    b2 = 13.0 / 12.0 * (c - 2.0 * d + e) ** 2 + 0.25 * (3.0 * c - 4.0 * d + e) ** 2
    tau = abs(b0 - b2)
    a0 = (1.0 + (tau / (b0 + EPS_WENO)) ** 2) / 16.0
    a1 = 10.0 * (1.0 + (tau / (b1 + EPS_WENO)) ** 2) / 16.0
    a2 = 5.0 * (1.0 + (tau / (b2 + EPS_WENO)) ** 2) / 16.0
    return (a0 * p0 + a1 * p1 + a2 * p2) / (a0 + a1 + a2)


@njit(cache=True)
def hllc(a, nl, wxl, wyl, tl, nr, wxr, wyr, tr):
    """HLLC flux of the Euler part along axis ``a`` between two primitive states (gamma = 2,
    p = N T~/2, c = sqrt(T~); Davis wave speeds)."""
    ul, ur = (wxl, wxr) if a == 0 else (wyl, wyr)
    cl, cr = math.sqrt(tl), math.sqrt(tr)
    sl, sr = min(ul - cl, ur - cr), max(ul + cl, ur + cr)
    if sl >= 0.0:
        return eq.flux(a, nl, wxl, wyl, tl, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    if sr <= 0.0:
        return eq.flux(a, nr, wxr, wyr, tr, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    pl, pr = 0.5 * nl * tl, 0.5 * nr * tr
    s_star = (pr - pl + nl * ul * (sl - ul) - nr * ur * (sr - ur)) / (nl * (sl - ul) - nr * (sr - ur))
    if s_star >= 0.0:
        s, n, wx, wy, t, un, p = sl, nl, wxl, wyl, tl, ul, pl
    else:
        s, n, wx, wy, t, un, p = sr, nr, wxr, wyr, tr, ur, pr
    fn, fmx, fmy, fe = eq.flux(a, n, wx, wy, t, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    e = p + 0.5 * n * (wx * wx + wy * wy)
    f = n * (s - un) / (s - s_star)
    smx, smy = (f * s_star, f * wy) if a == 0 else (f * wx, f * s_star)
    se = f * (e / n + (s_star - un) * (s_star + p / (n * (s - un))))
    return fn + s * (f - n), fmx + s * (smx - n * wx), fmy + s * (smy - n * wy), fe + s * (se - e)


@njit(cache=True)
def _face_state(prim, wx, wy, i, j, di, dj, sign, q):
    """Fill ``q`` with the WENO-Z face state of cell (i, j) on its ``sign`` side along (di, dj),
    scaled toward the cell's state if its N or T~ is below FACE_FLOOR of the cell's
    (``wx``, ``wy``: :func:`wrap` tables)."""
    im2, jm2 = wx[3 - 2 * sign * di, i], wy[3 - 2 * sign * dj, j]
    im1, jm1 = wx[3 - sign * di, i], wy[3 - sign * dj, j]
    ip1, jp1 = wx[3 + sign * di, i], wy[3 + sign * dj, j]
    ip2, jp2 = wx[3 + 2 * sign * di, i], wy[3 + 2 * sign * dj, j]
    for f in range(4):
        q[f] = weno5z(prim[f, im2, jm2], prim[f, im1, jm1], prim[f, i, j], prim[f, ip1, jp1], prim[f, ip2, jp2])
    theta = 1.0
    for f in (0, 3):
        c = prim[f, i, j]
        if q[f] < FACE_FLOOR * c:
            theta = min(theta, (1.0 - FACE_FLOOR) * c / (c - q[f]))
    if theta < 1.0:
        for f in range(4):
            q[f] = prim[f, i, j] + theta * (q[f] - prim[f, i, j])


@njit(cache=True)
def wrap(n):
    """Periodic neighbour table: ``wrap(n)[3 + d, i] = (i + d) % n`` for d = -3 .. 3 (a load
    instead of an integer division in the stencil loops)."""
    table = np.empty((7, n), dtype=np.int64)
    for d in range(-3, 4):
        for i in range(n):
            table[3 + d, i] = (i + d) % n
    return table


@njit(cache=True)
def central_derivatives(prim, dx, dy, dw):
    """``dw[b, f]``: fourth-order central d omega_f/dx_b per cell (f = 0: x, 1: y)."""
    nx, ny = prim.shape[1], prim.shape[2]
    wx, wy = wrap(nx), wrap(ny)
    for f in range(2):
        for i in range(nx):
            im2, im1, ip1, ip2 = wx[1, i], wx[2, i], wx[4, i], wx[5, i]
            for j in range(ny):
                jm2, jm1, jp1, jp2 = wy[1, j], wy[2, j], wy[4, j], wy[5, j]
                dw[0, f, i, j] = (prim[1 + f, im2, j] - 8 * prim[1 + f, im1, j]
                                  + 8 * prim[1 + f, ip1, j] - prim[1 + f, ip2, j]) / (12 * dx)
                dw[1, f, i, j] = (prim[1 + f, i, jm2] - 8 * prim[1 + f, i, jm1]
                                  + 8 * prim[1 + f, i, jp1] - prim[1 + f, i, jp2]) / (12 * dy)


@njit(cache=True)
def _dissipative_flux(prim, coef, dw, wx, wy, a, i, j, dx, dy):
    """Stress, heat and Dufour fluxes through the face between cell (i, j) and its upper
    neighbour along axis ``a``, fourth order (module docstring)."""
    di, dj = (1, 0) if a == 0 else (0, 1)
    h = dx if a == 0 else dy
    c0 = (wx[3 - di, i], wy[3 - dj, j])
    c1 = (i, j)
    c2 = (wx[3 + di, i], wy[3 + dj, j])
    c3 = (wx[3 + 2 * di, i], wy[3 + 2 * dj, j])

    def interp(v0, v1, v2, v3):
        return (-v0 + 9.0 * v1 + 9.0 * v2 - v3) / 16.0

    def value(f):
        return interp(prim[f, c0[0], c0[1]], prim[f, c1[0], c1[1]], prim[f, c2[0], c2[1]], prim[f, c3[0], c3[1]])

    def prefactor(f):
        lo, hi = coef[f, c1[0], c1[1]], coef[f, c2[0], c2[1]]
        v = interp(coef[f, c0[0], c0[1]], lo, hi, coef[f, c3[0], c3[1]])
        return v if v >= 0.5 * min(lo, hi) else 0.5 * (lo + hi)

    def normal(f):
        return (prim[f, c0[0], c0[1]] - 27.0 * prim[f, c1[0], c1[1]] + 27.0 * prim[f, c2[0], c2[1]]
                - prim[f, c3[0], c3[1]]) / (24.0 * h)

    def tangential(f):
        b = 1 - a
        return interp(dw[b, f, c0[0], c0[1]], dw[b, f, c1[0], c1[1]], dw[b, f, c2[0], c2[1]], dw[b, f, c3[0], c3[1]])

    if a == 0:
        dwxx, dwyx, dwxy, dwyy = normal(1), normal(2), tangential(0), tangential(1)
    else:
        dwxy, dwyy, dwxx, dwyx = normal(1), normal(2), tangential(0), tangential(1)
    _, gmx, gmy, ge = eq.flux(a, 0.0, value(1), value(2), 0.0, prefactor(0), prefactor(1), prefactor(2),
                              dwxx, dwxy, dwyx, dwyy, normal(3), normal(0))
    return gmx, gmy, ge


@njit(cache=True)
def _axis_fluxes(prim, coef, dw, a, dx, dy, parts, g):
    """``g[:, i, j]``: the face flux G (module docstring) of ``parts`` (ALL, EULER or DISSIPATIVE)
    through the upper face along ``a``."""
    nx, ny = prim.shape[1], prim.shape[2]
    di, dj = (1, 0) if a == 0 else (0, 1)
    ql, qr = np.empty(4), np.empty(4)
    f = np.zeros((4, nx, ny))
    wx, wy = wrap(nx), wrap(ny)
    for i in range(nx):
        for j in range(ny):
            if parts != DISSIPATIVE:
                k, l = wx[3 + di, i], wy[3 + dj, j]
                _face_state(prim, wx, wy, i, j, di, dj, 1, ql)
                _face_state(prim, wx, wy, k, l, di, dj, -1, qr)
                f[0, i, j], f[1, i, j], f[2, i, j], f[3, i, j] = hllc(a, ql[0], ql[1], ql[2], ql[3],
                                                                      qr[0], qr[1], qr[2], qr[3])
            if parts != EULER:
                gmx, gmy, ge = _dissipative_flux(prim, coef, dw, wx, wy, a, i, j, dx, dy)
                f[1, i, j] += gmx
                f[2, i, j] += gmy
                f[3, i, j] += ge
    for v in range(4):
        for i in range(nx):
            for j in range(ny):
                lo, hi = f[v, wx[3 - di, i], wy[3 - dj, j]], f[v, wx[3 + di, i], wy[3 + dj, j]]
                g[v, i, j] = (26.0 * f[v, i, j] - lo - hi) / 24.0


@njit(cache=True)
def _fluxes_and_sources(u, dx, dy, d_h, zeta_h, kd, parts, prim, coef, gx, gy, src):
    """Primitive fields, prefactors, face fluxes and sources (zero for DISSIPATIVE) of ``parts``
    of du/ds at ``u``; ``(status, cell)``."""
    status, where = fd.cell_fields(u, d_h, kd, prim, coef)
    if status != eq.OK:
        return status, where
    nx, ny = prim.shape[1], prim.shape[2]
    dw = np.empty((2, 2, nx, ny))
    central_derivatives(prim, dx, dy, dw)
    _axis_fluxes(prim, coef, dw, 0, dx, dy, parts, gx)
    _axis_fluxes(prim, coef, dw, 1, dx, dy, parts, gy)
    src[...] = 0.0
    if parts != DISSIPATIVE:
        eq.add_sources(u, coef, dw[0, 0] + dw[1, 1], zeta_h, src)
    return eq.OK, -1


@njit(cache=True)
def rhs(u, out, dx, dy, d_h, zeta_h, kd, parts=ALL):
    """Fill ``out`` with the ``parts`` (ALL, EULER: Euler fluxes and sources, DISSIPATIVE) of
    du/ds (unlimited fluxes); return ``(status, flat index of first bad cell)``."""
    _, nx, ny = u.shape
    prim, coef = np.empty((4, nx, ny)), np.empty((eq.N_COEF, nx, ny))
    gx, gy, src = np.empty((4, nx, ny)), np.empty((4, nx, ny)), np.empty((4, nx, ny))
    status, where = _fluxes_and_sources(u, dx, dy, d_h, zeta_h, kd, parts, prim, coef, gx, gy, src)
    if status != eq.OK:
        return status, where
    fd.flux_divergence(gx, gy, dx, dy, out)
    out += src
    return eq.OK, -1


@njit(cache=True)
def _admissible(n, mx, my, e, eps_n, eps_e):
    return n >= eps_n and e - 0.5 * (mx * mx + my * my) / n >= eps_e


@njit(cache=True)
def limiter_theta(u, c, low, high):
    """Largest theta in [0, 1] with ``u + c (low + theta (high - low))`` admissible (N and the
    internal energy >= EPS, or >= their values at theta = 0 if smaller); bisection, since the
    admissible set is convex."""
    a0, a1, a2, a3 = u[0] + c * low[0], u[1] + c * low[1], u[2] + c * low[2], u[3] + c * low[3]
    b0, b1, b2, b3 = c * (high[0] - low[0]), c * (high[1] - low[1]), c * (high[2] - low[2]), c * (high[3] - low[3])
    eps_n = min(EPS, a0)
    eps_e = min(EPS, a3 - 0.5 * (a1 * a1 + a2 * a2) / a0)
    if _admissible(a0 + b0, a1 + b1, a2 + b2, a3 + b3, eps_n, eps_e):
        return 1.0
    lo, hi = 0.0, 1.0
    for _ in range(BISECTIONS):
        mid = 0.5 * (lo + hi)
        if _admissible(a0 + mid * b0, a1 + mid * b1, a2 + mid * b2, a3 + mid * b3, eps_n, eps_e):
            lo = mid
        else:
            hi = mid
    return lo


@njit(cache=True)
def source_step(u, s):
    """Largest tau with ``u + tau s`` admissible (s: the sources, which leave N unchanged): the
    root of the concave quadratic 2 N (E + tau s_E) - |M + tau s_M|^2 (inf if none)."""
    f0 = 2.0 * u[0] * u[3] - u[1] * u[1] - u[2] * u[2]
    b = 2.0 * (u[0] * s[3] - u[1] * s[1] - u[2] * s[2])
    q = s[1] * s[1] + s[2] * s[2]
    if q == 0.0:
        return math.inf if b >= 0.0 else -f0 / b
    root = math.sqrt(b * b + 4.0 * q * f0)
    return (b + root) / (2.0 * q) if b >= 0.0 else 2.0 * f0 / (root - b)   # no cancellation


@njit(cache=True)
def diffusive_time(prim, coef, dx, dy):
    """``min(dx, dy)^2 / max(nu, chi)``: the time scale of the dissipative part (viscosity
    nu = eta/N, heat diffusivity chi = 2 kappa/N of each cell's prefactors)."""
    nu = 0.0
    for i in range(prim.shape[1]):
        for j in range(prim.shape[2]):
            nu = max(nu, max(coef[0, i, j], 2.0 * coef[1, i, j]) / prim[0, i, j])
    return min(dx, dy) ** 2 / nu


@njit(cache=True)
def _face_rates(u, prim, src, dx, dy, rx, ry, rs):
    """Per cell: ``rx = max Rusanov speed of its two x faces / dx`` (``ry`` likewise) and
    ``rs = 1/source_step`` (module docstring); returns ``max(2 rx + 2 ry + rs)``, the inverse
    of the largest dt of the time-step condition."""
    nx, ny = prim.shape[1], prim.shape[2]
    sx, sy = np.empty((nx, ny)), np.empty((nx, ny))
    for i in range(nx):
        for j in range(ny):
            c = math.sqrt(prim[3, i, j])
            sx[i, j], sy[i, j] = abs(prim[1, i, j]) + c, abs(prim[2, i, j]) + c
    worst = 0.0
    wx, wy = wrap(nx), wrap(ny)
    for i in range(nx):
        for j in range(ny):
            rx[i, j] = max(sx[wx[2, i], j], sx[i, j], sx[wx[4, i], j]) / dx
            ry[i, j] = max(sy[i, wy[2, j]], sy[i, j], sy[i, wy[4, j]]) / dy
            rs[i, j] = 1.0 / source_step(u[:, i, j], src[:, i, j])
            worst = max(worst, 2.0 * rx[i, j] + 2.0 * ry[i, j] + rs[i, j])
    return worst


@njit(cache=True)
def step_bounds(u, dx, dy, d_h, zeta_h, kd):
    """``(status, cell, largest dt of the time-step condition of EULER, diffusive_time)`` at
    ``u``, without the fluxes."""
    _, nx, ny = u.shape
    prim, coef, src = np.empty((4, nx, ny)), np.empty((eq.N_COEF, nx, ny)), np.zeros((4, nx, ny))
    status, where = fd.cell_fields(u, d_h, kd, prim, coef)
    if status != eq.OK:
        return status, where, math.nan, math.nan
    dw = np.empty((2, 2, nx, ny))
    central_derivatives(prim, dx, dy, dw)
    eq.add_sources(u, coef, dw[0, 0] + dw[1, 1], zeta_h, src)
    rx, ry, rs = np.empty((nx, ny)), np.empty((nx, ny)), np.empty((nx, ny))
    return eq.OK, -1, 1.0 / _face_rates(u, prim, src, dx, dy, rx, ry, rs), diffusive_time(prim, coef, dx, dy)


@njit(cache=True)
def positive_euler_step(u, dt, dx, dy, d_h, zeta_h, kd, out, parts=ALL):
    """``out = u + dt du/ds`` of ``parts`` (:func:`rhs`) with the positivity-limited fluxes (module
    docstring); ``dt < 0`` means ``|dt|`` times the largest step of the time-step condition at
    ``u`` (and, for ALL, of diffusive stability).  Returns ``(status, cell, dt)``;
    ``STEP_TOO_LARGE`` if ``dt`` violates the time-step condition at ``u``.  DISSIPATIVE (``dt >
    0``) limits against the zero flux, so it keeps N, T~ > 0 for any dt (stability is the
    caller's)."""
    _, nx, ny = u.shape
    prim, coef = np.empty((4, nx, ny)), np.empty((eq.N_COEF, nx, ny))
    gx, gy, src = np.empty((4, nx, ny)), np.empty((4, nx, ny)), np.empty((4, nx, ny))
    status, where = _fluxes_and_sources(u, dx, dy, d_h, zeta_h, kd, parts, prim, coef, gx, gy, src)
    if status != eq.OK:
        return status, where, dt
    rx, ry, rs = np.empty((nx, ny)), np.empty((nx, ny)), np.empty((nx, ny))
    worst = _face_rates(u, prim, src, dx, dy, rx, ry, rs)
    if parts == DISSIPATIVE:          # G_L = 0: every part is u at theta = 0, for any weights (1/5 here)
        rx[...], ry[...] = 5.0 * dt, 5.0 * dt
        worst = 0.0
    elif dt < 0.0:
        bound = 1.0 / worst
        if parts == ALL:
            bound = min(bound, DIFFUSION_NUMBER * diffusive_time(prim, coef, dx, dy))
        dt = -dt * bound
    for i in range(nx):
        for j in range(ny):
            if parts == DISSIPATIVE:
                break
            r = 2.0 * rx[i, j] + 2.0 * ry[i, j] + rs[i, j]
            if dt * r > 1.0:
                return STEP_TOO_LARGE, i * ny + j, dt
            slack = (1.0 - dt * r) / 5.0         # spread over the five parts: all weights > 0
            rx[i, j] = dt / (dt * rx[i, j] + slack)   # dt / W_x of the cell
            ry[i, j] = dt / (dt * ry[i, j] + slack)
    low = np.empty(4)
    wx, wy = wrap(nx), wrap(ny)
    for a, g, h, cw in ((0, gx, dx, rx), (1, gy, dy, ry)):
        di, dj = (1, 0) if a == 0 else (0, 1)
        for i in range(nx):
            for j in range(ny):
                k, l = wx[3 + di, i], wy[3 + dj, j]
                if parts == DISSIPATIVE:
                    low[:] = 0.0
                else:
                    low[0], low[1], low[2], low[3] = fv.rusanov(a, prim[0, i, j], prim[1, i, j], prim[2, i, j],
                                                                prim[3, i, j], prim[0, k, l], prim[1, k, l],
                                                                prim[2, k, l], prim[3, k, l])
                theta = min(limiter_theta(u[:, i, j], -cw[i, j] / h, low, g[:, i, j]),
                            limiter_theta(u[:, k, l], cw[k, l] / h, low, g[:, i, j]))
                for f in range(4):
                    g[f, i, j] = low[f] + theta * (g[f, i, j] - low[f])
    fd.flux_divergence(gx, gy, dx, dy, out)
    for f in range(4):
        for i in range(nx):
            for j in range(ny):
                out[f, i, j] = u[f, i, j] + dt * (out[f, i, j] + src[f, i, j])
    return eq.OK, -1, dt


@register
class WENO(Discretisation):
    """The scheme of this module on ``grid`` (arguments: :class:`~confgas.pde.schemes.Discretisation`);
    :meth:`positive_euler_step`, :meth:`dissipative_rate` and :meth:`step_bounds` serve the SSP
    solvers (:mod:`.ssp`)."""

    name = "weno"
    linearised = False

    def rate(self, u, out, d_h, zeta_h):
        dx, dy = self.grid.discretization
        return rhs(u, out, dx, dy, d_h, zeta_h, self.kd)

    def positive_euler_step(self, u, dt, d_h, zeta_h, out, parts=ALL):
        dx, dy = self.grid.discretization
        return positive_euler_step(u, dt, dx, dy, d_h, zeta_h, self.kd, out, parts)

    def dissipative_rate(self, u, out, d_h):
        """The DISSIPATIVE part of du/ds (:func:`rhs`) into ``out``; ``(status, cell)``."""
        dx, dy = self.grid.discretization
        return rhs(u, out, dx, dy, d_h, 0.0, self.kd, DISSIPATIVE)

    def step_bounds(self, u, d_h, zeta_h):
        dx, dy = self.grid.discretization
        return step_bounds(u, dx, dy, d_h, zeta_h, self.kd)
