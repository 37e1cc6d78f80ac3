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

Implementation: the kernels work on fields padded with G periodic ghost layers in one work array
per discretisation (:func:`work_array`, allocated once), in sweeps along rows with unit stride and
no allocation; both face states of a cell come from one set of WENO-Z smoothness indicators
(:func:`weno5z_pair`), and the small scalar helpers are inlined so that Numba vectorises the
reconstruction; the per-axis kernels reach their loops through a dispatcher that passes the axis
as a literal (``_weno_faces`` -> ``_weno_faces_along``), so the strides are constants.  Results
agree with the cell-by-cell formulation to round-off (1e-14).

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
from . import fv, transport, weno_noise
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


G = 3                # ghost layers of the padded work arrays (the widest reach: 2 cells beyond a face's neighbour)
# slots of the work array (work_array), each padded to (nx + 2G, ny + 2G): the primitive fields and p* (the
# pressure factor, reconstructed with them in an Enskog run), the prefactors, d omega_f/dx_b (slot DW + 2 b + f),
# the face states (primitives and p*) at the lower and upper faces, the face fluxes F and G, the state u, the
# Rusanov speeds per axis, r_a then dt/W_a per axis, r_S, sources, div omega, the smoothness floors of the
# reconstructed fields (zero but with noise)
P, PS, C = 0, 4, 5
DW = C + eq.N_COEF
QM, QP, F, GF, U, S, CW, RS, SRC, DIV, EW = (DW + o for o in (4, 9, 14, 18, 22, 26, 28, 30, 31, 35, 36))
N_SLOTS = EW + 5


def work_array(nx, ny):
    """The work array of the kernels on an nx x ny grid (allocated once per discretisation); p* = 1 at the
    faces (a dilute run never changes it)."""
    work = np.zeros((N_SLOTS, nx + 2 * G, ny + 2 * G))
    work[QM + 4] = work[QP + 4] = 1.0
    return work


@njit(cache=True, error_model="numpy")
def fill(a):
    """Periodic ghost layers of the padded fields ``a[m, nx + 2G, ny + 2G]`` from their interior
    (nx, ny >= G)."""
    m, px, py = a.shape
    nx, ny = px - 2 * G, py - 2 * G
    for f in range(m):
        for i in range(G, G + nx):
            for g in range(G):
                a[f, i, g] = a[f, i, g + ny]
                a[f, i, G + ny + g] = a[f, i, G + g]
        for g in range(G):
            for j in range(py):
                a[f, g, j] = a[f, g + nx, j]
                a[f, G + nx + g, j] = a[f, G + g, j]


@njit(cache=True, error_model="numpy", inline="always")
def weno5z_pair(a, b, c, d, e, eps=EPS_WENO):
    """WENO-Z interpolation at the two faces of the cell of point value ``c`` from the five values
    ``a .. e``: ``(value at the face toward a, value at the face toward e)``.  The two share the
    smoothness indicators (mirrored).  Linear weights (1, 10, 5)/16 give the fifth-order
    interpolant (3, -20, 90, 60, -5)/128; ``eps`` is the floor of the smoothness indicators (variations
    far below it are reconstructed with the linear weights)."""
    b0 = 13.0 / 12.0 * (a - 2.0 * b + c) ** 2 + 0.25 * (a - 4.0 * b + 3.0 * c) ** 2
    b1 = 13.0 / 12.0 * (b - 2.0 * c + d) ** 2 + 0.25 * (b - d) ** 2
    b2 = 13.0 / 12.0 * (c - 2.0 * d + e) ** 2 + 0.25 * (3.0 * c - 4.0 * d + e) ** 2
    tau = abs(b0 - b2)
    z0 = 1.0 + (tau / (b0 + eps)) ** 2
    z1 = 10.0 * (1.0 + (tau / (b1 + eps)) ** 2)
    z2 = 1.0 + (tau / (b2 + eps)) ** 2
    up = ((z0 * (3.0 * a - 10.0 * b + 15.0 * c) + z1 * (-b + 6.0 * c + 3.0 * d) + 5.0 * z2 * (3.0 * c + 6.0 * d - e))
          / (8.0 * (z0 + z1 + 5.0 * z2)))
    down = ((z2 * (3.0 * e - 10.0 * d + 15.0 * c) + z1 * (-d + 6.0 * c + 3.0 * b) + 5.0 * z0 * (3.0 * c + 6.0 * b - a))
            / (8.0 * (z2 + z1 + 5.0 * z0)))
    return down, up


@njit(cache=True, error_model="numpy")
def weno5z(a, b, c, d, e):
    """WENO-Z interpolation at the face between the point values ``c`` and ``d`` (upwind side ``c``)."""
    return weno5z_pair(a, b, c, d, e)[1]


@njit(cache=True, error_model="numpy", inline="always")
def hllc(a, nl, wxl, wyl, tl, psl, gl, nr, wxr, wyr, tr, psr, gr):
    """HLLC flux of the Euler part along axis ``a`` between two primitive states with pressure
    p = N T~ p*/2 (``psl``, ``psr`` = p*: 1 dilute) and signal speeds c = sqrt(T~ g) (``gl``, ``gr``: the
    ``sound`` factor of :mod:`.transport`, 1 dilute); Davis wave speeds.  The star states are Toro's, valid for
    any equation of state (the internal energy is N T~/2 at every density)."""
    ul, ur = (wxl, wxr) if a == 0 else (wyl, wyr)
    cl, cr = math.sqrt(tl * gl), math.sqrt(tr * gr)
    sl, sr = min(ul - cl, ur - cr), max(ul + cl, ur + cr)
    if sl >= 0.0:
        return eq.flux(a, nl, wxl, wyl, tl, psl, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    if sr <= 0.0:
        return eq.flux(a, nr, wxr, wyr, tr, psr, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    pl, pr = 0.5 * nl * tl * psl, 0.5 * nr * tr * psr
    s_star = (pr - pl + nl * ul * (sl - ul) - nr * ur * (sr - ur)) / (nl * (sl - ul) - nr * (sr - ur))
    if s_star >= 0.0:
        s, n, wx, wy, t, un, p, ps = sl, nl, wxl, wyl, tl, ul, pl, psl
    else:
        s, n, wx, wy, t, un, p, ps = sr, nr, wxr, wyr, tr, ur, pr, psr
    fn, fmx, fmy, fe = eq.flux(a, n, wx, wy, t, ps, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    e = 0.5 * n * t + 0.5 * n * (wx * wx + wy * wy)
    f = n * (s - un) / (s - s_star)
    smx, smy = (f * s_star, f * wy) if a == 0 else (f * wx, f * s_star)
    se = f * (e / n + (s_star - un) * (s_star + p / (n * (s - un))))
    return fn + s * (f - n), fmx + s * (smx - n * wx), fmy + s * (smy - n * wy), fe + s * (se - e)


@njit(cache=True, error_model="numpy", inline="always")
def _weno_faces_along(p, a, qm, qp, floor):
    """Face states of every interior cell along axis ``a`` from the padded primitive fields ``p``
    (and p* as a fifth field of an Enskog run: ``p``, ``qm``, ``qp`` with five rows):
    ``qp`` at its upper face, ``qm`` at its lower, by WENO-Z with the smoothness floors ``EPS_WENO + floor``
    (padded, per field and cell: zero but with noise, :func:`confgas.pde.weno_noise.smoothness_floors`); each
    side scaled toward the cell's state where its N or T~ falls below FACE_FLOOR of the cell's (Zhang–Shu
    linear scaling);
    ghosts filled."""
    _, px, py = p.shape
    di, dj = (1, 0) if a == 0 else (0, 1)
    for f in range(p.shape[0]):
        for i in range(G, px - G):
            for j in range(G, py - G):
                qm[f, i, j], qp[f, i, j] = weno5z_pair(p[f, i - 2 * di, j - 2 * dj], p[f, i - di, j - dj], p[f, i, j],
                                                       p[f, i + di, j + dj], p[f, i + 2 * di, j + 2 * dj],
                                                       EPS_WENO + floor[f, i, j])
    for q in (qm, qp):
        for i in range(G, px - G):
            for j in range(G, py - G):
                theta = 1.0
                for f in (0, 3):
                    if q[f, i, j] < FACE_FLOOR * p[f, i, j]:
                        theta = min(theta, (1.0 - FACE_FLOOR) * p[f, i, j] / (p[f, i, j] - q[f, i, j]))
                if theta < 1.0:
                    for f in range(p.shape[0]):
                        q[f, i, j] = p[f, i, j] + theta * (q[f, i, j] - p[f, i, j])
        fill(q)


@njit(cache=True, error_model="numpy")
def _weno_faces(p, a, qm, qp, floor):
    """:func:`_weno_faces_along` with the axis a literal (inlined):
    constant strides, so the loops vectorise (10-30 % faster per call at 128^2)."""
    if a == 0:
        _weno_faces_along(p, 0, qm, qp, floor)
    else:
        _weno_faces_along(p, 1, qm, qp, floor)


@njit(cache=True, error_model="numpy", inline="always")
def _hllc_fluxes_along(a, qm, qp, g, f):
    """``f[:, i, j]``: HLLC between the face states of interior cell (i, j) and its upper neighbour along ``a``
    (p* of the face states: row 4 of ``qm``, ``qp``; signal-speed factors ``g`` of the two cells)."""
    _, px, py = f.shape
    di, dj = (1, 0) if a == 0 else (0, 1)
    for i in range(G, px - G):
        for j in range(G, py - G):
            k, l = i + di, j + dj
            f[0, i, j], f[1, i, j], f[2, i, j], f[3, i, j] = hllc(
                a, qp[0, i, j], qp[1, i, j], qp[2, i, j], qp[3, i, j], qp[4, i, j], g[i, j],
                qm[0, k, l], qm[1, k, l], qm[2, k, l], qm[3, k, l], qm[4, k, l], g[k, l])


@njit(cache=True, error_model="numpy")
def _hllc_fluxes(a, qm, qp, g, f):
    """:func:`_hllc_fluxes_along` with the axis a literal (inlined):
    constant strides, so the loops vectorise (10-30 % faster per call at 128^2)."""
    if a == 0:
        _hllc_fluxes_along(0, qm, qp, g, f)
    else:
        _hllc_fluxes_along(1, qm, qp, g, f)


@njit(cache=True, error_model="numpy", inline="always")
def _dissipative_flux(p, c, dw, a, i, j, h):
    """Stress, heat and Dufour fluxes through the face between the padded cell (i, j) and its upper
    neighbour along axis ``a``, fourth order (module docstring)."""
    di, dj = (1, 0) if a == 0 else (0, 1)
    i0, j0, i2, j2, i3, j3 = i - di, j - dj, i + di, j + dj, i + 2 * di, j + 2 * dj

    def value(v, s):
        return (-v[s, i0, j0] + 9.0 * v[s, i, j] + 9.0 * v[s, i2, j2] - v[s, i3, j3]) / 16.0

    def prefactor(s):
        lo, hi, v = c[s, i, j], c[s, i2, j2], value(c, s)
        return v if v >= 0.5 * min(lo, hi) else 0.5 * (lo + hi)

    def normal(s):
        return (p[s, i0, j0] - 27.0 * p[s, i, j] + 27.0 * p[s, i2, j2] - p[s, i3, j3]) / (24.0 * h)

    tx, ty = value(dw, 2 * (1 - a)), value(dw, 2 * (1 - a) + 1)     # d omega_x, d omega_y along the face
    if a == 0:
        dwxx, dwyx, dwxy, dwyy = normal(1), normal(2), tx, ty
    else:
        dwxy, dwyy, dwxx, dwyx = normal(1), normal(2), tx, ty
    return eq.flux(a, 0.0, value(p, 1), value(p, 2), 0.0, 1.0, prefactor(0), prefactor(6), prefactor(1), prefactor(2),
                   dwxx, dwxy, dwyx, dwyy, normal(3), normal(0))[1:]


@njit(cache=True, error_model="numpy", inline="always")
def _add_dissipative_fluxes_along(p, c, dw, a, h, f):
    """``f[1:, i, j] +=`` the dissipative fluxes through the upper face along ``a`` of cell (i, j),
    on the faces that the flux differences of the interior read: interior across ``a``, from two
    below the interior to one beyond it along ``a`` (``p``, ``c``, ``dw``: ghosts filled)."""
    _, px, py = f.shape
    i_lo, i_hi = (G - 2, px - G + 1) if a == 0 else (G, px - G)
    j_lo, j_hi = (G, py - G) if a == 0 else (G - 2, py - G + 1)
    for i in range(i_lo, i_hi):
        for j in range(j_lo, j_hi):
            gmx, gmy, ge = _dissipative_flux(p, c, dw, a, i, j, h)
            f[1, i, j] += gmx
            f[2, i, j] += gmy
            f[3, i, j] += ge


@njit(cache=True, error_model="numpy")
def _add_dissipative_fluxes(p, c, dw, a, h, f):
    """:func:`_add_dissipative_fluxes_along` with the axis a literal (inlined):
    constant strides, so the loops vectorise (10-30 % faster per call at 128^2)."""
    if a == 0:
        _add_dissipative_fluxes_along(p, c, dw, 0, h, f)
    else:
        _add_dissipative_fluxes_along(p, c, dw, 1, h, f)


@njit(cache=True, error_model="numpy")
def _corrected(f, a, g):
    """``g = (26 F_i - F_{i-1} - F_{i+1})/24`` along ``a`` on the interior (the face flux G of the
    module docstring from the face-centre fluxes F)."""
    _, px, py = f.shape
    di, dj = (1, 0) if a == 0 else (0, 1)
    for v in range(4):
        for i in range(G, px - G):
            for j in range(G, py - G):
                g[v, i, j] = (26.0 * f[v, i, j] - f[v, i - di, j - dj] - f[v, i + di, j + dj]) / 24.0


@njit(cache=True, error_model="numpy")
def _face_centre_fluxes(work, a, h, parts, dense):
    """Slots F: the flux at the face centre of ``parts`` (ALL, EULER or DISSIPATIVE; HLLC between
    the face states plus the dissipative flux) through the upper face along ``a`` of every cell
    whose flux the interior's differences read (the HLLC part on every cell, by its ghosts); ``dense``:
    reconstruct p* with the primitives (else it stays 1 at the faces)."""
    f = work[F:F + 4]
    if parts != DISSIPATIVE:
        rows = 5 if dense else 4
        _weno_faces(work[P:P + rows], a, work[QM:QM + rows], work[QP:QP + rows], work[EW:EW + rows])
        _hllc_fluxes(a, work[QM:QM + 5], work[QP:QP + 5], work[C + 7], f)
        fill(f)
    else:
        f[...] = 0.0
    if parts != EULER:
        _add_dissipative_fluxes(work[P:P + 4], work[C:C + eq.N_COEF], work[DW:DW + 4], a, h, f)


@njit(cache=True, error_model="numpy")
def _subtract_flux_difference(f, a, h, out):
    """``out -= (G_{i+1/2} - G_{i-1/2})/h`` along ``a`` from the face-centre fluxes F (padded;
    ``f[:, i]`` at the upper face of cell i): with G of the module docstring the difference is
    ``(F_{i-3/2} - 27 F_{i-1/2} + 27 F_{i+1/2} - F_{i+3/2})/(24 h)``."""
    _, nx, ny = out.shape
    di, dj = (1, 0) if a == 0 else (0, 1)
    for v in range(4):
        for i in range(G, G + nx):
            for j in range(G, G + ny):
                out[v, i - G, j - G] -= (f[v, i - 2 * di, j - 2 * dj] - 27.0 * f[v, i - di, j - dj] + 27.0 * f[v, i, j]
                                         - f[v, i + di, j + dj]) / (24.0 * h)


@njit(cache=True, error_model="numpy")
def _subtract_divergence(g, a, h, out):
    """``out -= (G_{i+1/2} - G_{i-1/2})/h`` along ``a`` (``g``: padded; its ghosts filled first)."""
    _, nx, ny = out.shape
    di, dj = (1, 0) if a == 0 else (0, 1)
    fill(g)
    for v in range(4):
        for i in range(G, G + nx):
            for j in range(G, G + ny):
                out[v, i - G, j - G] -= (g[v, i, j] - g[v, i - di, j - dj]) / h


@njit(cache=True, error_model="numpy")
def _fields(u, dx, dy, d_h, zeta_h, kd, dens, parts, work):
    """Primitive fields, p*, prefactors (:func:`confgas.pde.transport.cell_coefficients`, ``dens`` as there)
    and the fourth-order central d omega/dx_b of ``u`` into the padded slots of ``work`` (ghosts filled), and
    the sources of ``parts`` (zero for DISSIPATIVE); ``(status, cell)``."""
    _, nx, ny = u.shape
    prim = work[P:P + 4, G:G + nx, G:G + ny]
    status, where = eq.primitives(u, prim)
    if status != eq.OK:
        return status, where
    status, where = transport.cell_coefficients(prim, d_h, kd, dens, work[C:C + eq.N_COEF, G:G + nx, G:G + ny])
    if status != eq.OK:
        return status, where
    fill(work[P:P + 4])
    fill(work[C:C + eq.N_COEF])
    work[PS] = work[C + 5]
    for f in range(2):
        for i in range(G, G + nx):
            for j in range(G, G + ny):
                work[DW + f, i, j] = (work[P + 1 + f, i - 2, j] - 8 * work[P + 1 + f, i - 1, j]
                                      + 8 * work[P + 1 + f, i + 1, j] - work[P + 1 + f, i + 2, j]) / (12 * dx)
                work[DW + 2 + f, i, j] = (work[P + 1 + f, i, j - 2] - 8 * work[P + 1 + f, i, j - 1]
                                          + 8 * work[P + 1 + f, i, j + 1] - work[P + 1 + f, i, j + 2]) / (12 * dy)
    fill(work[DW:DW + 4])
    src = work[SRC:SRC + 4, G:G + nx, G:G + ny]
    src[...] = 0.0
    if parts != DISSIPATIVE:
        div = work[DIV, G:G + nx, G:G + ny]
        div[...] = work[DW, G:G + nx, G:G + ny] + work[DW + 3, G:G + nx, G:G + ny]
        eq.add_sources(u, work[C:C + eq.N_COEF, G:G + nx, G:G + ny], div, zeta_h, src)
    return eq.OK, -1


@njit(cache=True, error_model="numpy")
def rhs(u, out, dx, dy, d_h, zeta_h, kd, dens, work, parts=ALL):
    """Fill ``out`` with the ``parts`` (ALL, EULER: Euler fluxes and sources, DISSIPATIVE) of
    du/ds (unlimited fluxes; ``work``: :func:`work_array`; ``dens``: the cells' (phi, chi, beta) of an Enskog
    table, :meth:`~confgas.pde.transport.LocalTransport.density_fields`); return ``(status, flat index of first
    bad cell)``."""
    _, nx, ny = u.shape
    status, where = _fields(u, dx, dy, d_h, zeta_h, kd, dens, parts, work)
    if status != eq.OK:
        return status, where
    out[...] = 0.0
    for a, h in ((0, dx), (1, dy)):
        _face_centre_fluxes(work, a, h, parts, transport.is_dense(kd))
        _subtract_flux_difference(work[F:F + 4], a, h, out)
    out += work[SRC:SRC + 4, G:G + nx, G:G + ny]
    return eq.OK, -1


@njit(cache=True, error_model="numpy", inline="always")
def _admissible(n, mx, my, e, eps_n, eps_e):
    return n >= eps_n and e - 0.5 * (mx * mx + my * my) / n >= eps_e


@njit(cache=True, error_model="numpy")
def limiter_theta(u0, u1, u2, u3, c, l0, l1, l2, l3, h0, h1, h2, h3):
    """Largest theta in [0, 1] with ``u + c (low + theta (high - low))`` admissible (N and the
    internal energy >= EPS, or >= their values at theta = 0 if smaller); bisection, since the
    admissible set is convex."""
    a0, a1, a2, a3 = u0 + c * l0, u1 + c * l1, u2 + c * l2, u3 + c * l3
    b0, b1, b2, b3 = c * (h0 - l0), c * (h1 - l1), c * (h2 - l2), c * (h3 - l3)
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


@njit(cache=True, error_model="numpy")
def _limit(u, p, c, cw, g, a, h, parts):
    """``g`` along ``a`` (padded, like the state ``u``, the primitive fields ``p``, the prefactors ``c`` and
    ``cw``: dt/W_a per cell): every interior face's G replaced by ``G_L + theta (G - G_L)``, theta the largest
    keeping both cells' parts admissible (:func:`limiter_theta`; G_L the Rusanov flux, zero for
    DISSIPATIVE).  A face whose unlimited parts have N and internal energy >= EPS on both sides
    keeps theta = 1 (as limiter_theta would) without G_L."""
    _, px, py = g.shape
    di, dj = (1, 0) if a == 0 else (0, 1)
    for i in range(G, px - G):
        for j in range(G, py - G):
            k, l = i + di, j + dj
            g0, g1, g2, g3 = g[0, i, j], g[1, i, j], g[2, i, j], g[3, i, j]
            cl, cr = -cw[a, i, j] / h, cw[a, k, l] / h
            ul0, ul1, ul2, ul3 = u[0, i, j], u[1, i, j], u[2, i, j], u[3, i, j]
            ur0, ur1, ur2, ur3 = u[0, k, l], u[1, k, l], u[2, k, l], u[3, k, l]
            if (_admissible(ul0 + cl * g0, ul1 + cl * g1, ul2 + cl * g2, ul3 + cl * g3, EPS, EPS)
                    and _admissible(ur0 + cr * g0, ur1 + cr * g1, ur2 + cr * g2, ur3 + cr * g3, EPS, EPS)):
                continue
            l0, l1, l2, l3 = 0.0, 0.0, 0.0, 0.0
            if parts != DISSIPATIVE:
                l0, l1, l2, l3 = fv.rusanov(a, p[0, i, j], p[1, i, j], p[2, i, j], p[3, i, j], c[5, i, j], c[7, i, j],
                                            p[0, k, l], p[1, k, l], p[2, k, l], p[3, k, l], c[5, k, l], c[7, k, l])
            theta = min(limiter_theta(ul0, ul1, ul2, ul3, cl, l0, l1, l2, l3, g0, g1, g2, g3),
                        limiter_theta(ur0, ur1, ur2, ur3, cr, l0, l1, l2, l3, g0, g1, g2, g3))
            g[0, i, j], g[1, i, j] = l0 + theta * (g0 - l0), l1 + theta * (g1 - l1)
            g[2, i, j], g[3, i, j] = l2 + theta * (g2 - l2), l3 + theta * (g3 - l3)


@njit(cache=True, error_model="numpy")
def source_step(n, mx, my, e, s_mx, s_my, s_e):
    """Largest tau with ``u + tau s`` admissible (s: the sources, which leave N unchanged): the
    root of the concave quadratic 2 N (E + tau s_E) - |M + tau s_M|^2 (inf if none)."""
    f0 = 2.0 * n * e - mx * mx - my * my
    b = 2.0 * (n * s_e - mx * s_mx - my * s_my)
    q = s_mx * s_mx + s_my * s_my
    if q == 0.0:
        return math.inf if b >= 0.0 else -f0 / b
    root = math.sqrt(b * b + 4.0 * q * f0)
    return (b + root) / (2.0 * q) if b >= 0.0 else 2.0 * f0 / (root - b)   # no cancellation


@njit(cache=True, error_model="numpy")
def diffusive_time(prim, coef, dx, dy):
    """``min(dx, dy)^2 / max(nu, chi)``: the time scale of the dissipative part (longitudinal viscosity
    nu = (eta + gamma)/N, heat diffusivity chi = 2 kappa/N of each cell's prefactors)."""
    nu = 0.0
    for i in range(prim.shape[1]):
        for j in range(prim.shape[2]):
            nu = max(nu, max(coef[0, i, j] + coef[6, i, j], 2.0 * coef[1, i, j]) / prim[0, i, j])
    return min(dx, dy) ** 2 / nu


@njit(cache=True, error_model="numpy")
def _face_rates(u, dx, dy, work):
    """Per interior cell: slots CW, CW + 1 = ``r_x`` (the largest Rusanov speed of its two x faces
    over dx), ``r_y``, and RS = ``r_S = 1/source_step`` (module docstring); returns
    ``max(2 r_x + 2 r_y + r_S)``, the inverse of the largest dt of the time-step condition."""
    _, px, py = work.shape
    for i in range(px):
        for j in range(py):
            c = math.sqrt(work[P + 3, i, j] * work[C + 7, i, j])
            work[S, i, j], work[S + 1, i, j] = abs(work[P + 1, i, j]) + c, abs(work[P + 2, i, j]) + c
    worst = 0.0
    for i in range(G, px - G):
        for j in range(G, py - G):
            rx = max(work[S, i - 1, j], work[S, i, j], work[S, i + 1, j]) / dx
            ry = max(work[S + 1, i, j - 1], work[S + 1, i, j], work[S + 1, i, j + 1]) / dy
            rs = 1.0 / source_step(u[0, i - G, j - G], u[1, i - G, j - G], u[2, i - G, j - G], u[3, i - G, j - G],
                                   work[SRC + 1, i, j], work[SRC + 2, i, j], work[SRC + 3, i, j])
            work[CW, i, j], work[CW + 1, i, j], work[RS, i, j] = rx, ry, rs
            worst = max(worst, 2.0 * rx + 2.0 * ry + rs)
    return worst


@njit(cache=True, error_model="numpy")
def step_bounds(u, dx, dy, d_h, zeta_h, kd, dens, work):
    """``(status, cell, largest dt of the time-step condition of EULER, diffusive_time)`` at
    ``u``, without the fluxes."""
    _, nx, ny = u.shape
    status, where = _fields(u, dx, dy, d_h, zeta_h, kd, dens, EULER, work)
    if status != eq.OK:
        return status, where, math.nan, math.nan
    worst = _face_rates(u, dx, dy, work)
    return eq.OK, -1, 1.0 / worst, diffusive_time(work[P:P + 4, G:G + nx, G:G + ny],
                                                  work[C:C + eq.N_COEF, G:G + nx, G:G + ny], dx, dy)


@njit(cache=True, error_model="numpy")
def positive_euler_step(u, dt, dx, dy, d_h, zeta_h, kd, dens, out, work, parts=ALL):
    """``out = u + dt du/ds`` of ``parts`` (:func:`rhs`) with the positivity-limited fluxes (module
    docstring); ``dt < 0`` means ``|dt|`` times the largest step of the time-step condition at
    ``u`` (and, for ALL, of diffusive stability).  Returns ``(status, cell, dt)``;
    ``STEP_TOO_LARGE`` if ``dt`` violates the time-step condition at ``u``.  DISSIPATIVE (``dt >
    0``) limits against the zero flux, so it keeps N, T~ > 0 for any dt (stability is the
    caller's)."""
    _, nx, ny = u.shape
    status, where = _fields(u, dx, dy, d_h, zeta_h, kd, dens, parts, work)
    if status != eq.OK:
        return status, where, dt
    if parts == DISSIPATIVE:          # G_L = 0: every part is u at theta = 0, for any weights (1/5 here)
        work[CW:CW + 2] = 5.0 * dt
    else:
        worst = _face_rates(u, dx, dy, work)
        if dt < 0.0:
            bound = 1.0 / worst
            if parts == ALL:
                bound = min(bound, DIFFUSION_NUMBER * diffusive_time(work[P:P + 4, G:G + nx, G:G + ny],
                                                                     work[C:C + eq.N_COEF, G:G + nx, G:G + ny], dx, dy))
            dt = -dt * bound
        for i in range(G, G + nx):
            for j in range(G, G + ny):
                rx, ry = work[CW, i, j], work[CW + 1, i, j]
                r = 2.0 * rx + 2.0 * ry + work[RS, i, j]
                if dt * r > 1.0:
                    return STEP_TOO_LARGE, (i - G) * ny + j - G, dt
                slack = (1.0 - dt * r) / 5.0         # spread over the five parts: all weights > 0
                work[CW, i, j] = dt / (dt * rx + slack)   # dt / W_x of the cell
                work[CW + 1, i, j] = dt / (dt * ry + slack)
        fill(work[CW:CW + 2])
    work[U:U + 4, G:G + nx, G:G + ny] = u
    fill(work[U:U + 4])
    out[...] = 0.0
    for a, h in ((0, dx), (1, dy)):
        _face_centre_fluxes(work, a, h, parts, transport.is_dense(kd))
        _corrected(work[F:F + 4], a, work[GF:GF + 4])
        _limit(work[U:U + 4], work[P:P + 4], work[C:C + eq.N_COEF], work[CW:CW + 2], work[GF:GF + 4], a, h, parts)
        _subtract_divergence(work[GF:GF + 4], a, h, out)
    for f in range(4):
        for i in range(nx):
            for j in range(ny):
                out[f, i, j] = u[f, i, j] + dt * (out[f, i, j] + work[SRC + f, G + i, G + j])
    return eq.OK, -1, dt


@register
class WENO(Discretisation):
    """The scheme of this module on ``grid`` (arguments: :class:`~confgas.pde.schemes.Discretisation`);
    :meth:`positive_euler_step`, :meth:`dissipative_rate`, :meth:`step_bounds` and :meth:`stochastic_step`
    serve the SSP solvers (:mod:`.ssp`).  Each call first checks the cells' packing fraction (an Enskog table)."""

    name = "weno"
    linearised = False
    dense = True
    fluctuating = True

    def __init__(self, grid, transport, **kwargs):
        super().__init__(grid, transport, **kwargs)
        self.work = work_array(*self.shape)
        self._noise_bands = {}      # k_max -> noise_band (each step of a noisy run reads it)

    def rate(self, u, out, d_h, zeta_h):
        status, where, dens = self.transport.density_fields(u[0])
        if status != eq.OK:
            return status, where
        dx, dy = self.grid.discretization
        return rhs(u, out, dx, dy, d_h, zeta_h, self.kd, dens, self.work)

    def positive_euler_step(self, u, dt, d_h, zeta_h, out, parts=ALL):
        status, where, dens = self.transport.density_fields(u[0])
        if status != eq.OK:
            return status, where, dt
        dx, dy = self.grid.discretization
        return positive_euler_step(u, dt, dx, dy, d_h, zeta_h, self.kd, dens, out, self.work, parts)

    def dissipative_rate(self, u, out, d_h):
        """The DISSIPATIVE part of du/ds (:func:`rhs`) into ``out``; ``(status, cell)``."""
        status, where, dens = self.transport.density_fields(u[0])
        if status != eq.OK:
            return status, where
        dx, dy = self.grid.discretization
        return rhs(u, out, dx, dy, d_h, 0.0, self.kd, dens, self.work, DISSIPATIVE)

    def step_bounds(self, u, d_h, zeta_h):
        status, where, dens = self.transport.density_fields(u[0])
        if status != eq.OK:
            return status, where, math.nan, math.nan
        dx, dy = self.grid.discretization
        return step_bounds(u, dx, dy, d_h, zeta_h, self.kd, dens, self.work)

    def noise_band(self, noise):
        """``(band, stiffness)`` of ``noise``: the rfft2-layout modes that get noise (None: all) and the
        largest :func:`~confgas.pde.weno_noise.dissipation_symbol` among them over the grid's largest (1: all)."""
        if noise.k_max not in self._noise_bands:
            self._noise_bands[noise.k_max] = self._band_of(noise)
        return self._noise_bands[noise.k_max]

    def _band_of(self, noise):
        if noise.k_max is None:
            return None, 1.0
        (nx, ny), (dx, dy) = self.shape, self.grid.discretization
        kx = 2 * np.pi * np.fft.fftfreq(nx, dx)[:, None]
        ky = 2 * np.pi * np.fft.rfftfreq(ny, dy)[None, :]
        band = noise.band(np.ones((nx, ny // 2 + 1)), -(kx ** 2 + ky ** 2))
        symbol = weno_noise.dissipation_symbol(kx, ky, dx, dy)
        largest = weno_noise.dissipation_symbol(np.pi / dx, np.pi / dy, dx, dy)
        return band, float(symbol[band].max(initial=0.0) / largest)

    def stochastic_step(self, u, d_h, z, noise, dt, out):
        """``out = u +`` one step ``dt`` of the limited stochastic increment of ``noise`` (a
        :class:`~confgas.pde.noise.Noise`; :mod:`confgas.pde.weno_noise`, ``z`` standard normals);
        ``(status, cell, limited faces)``.  Sets the smoothness floors of the reconstruction at ``u``
        (:func:`~confgas.pde.weno_noise.smoothness_floors`) for the steps until the next call."""
        status, where, dens = self.transport.density_fields(u[0])
        if status != eq.OK:
            return status, where, 0
        dx, dy = self.grid.discretization
        status, where = _fields(u, dx, dy, d_h, 0.0, self.kd, dens, DISSIPATIVE, self.work)
        if status != eq.OK:
            return status, where, 0
        nx, ny = self.shape
        prim, amp = self.work[P:P + 4, G:G + nx, G:G + ny], noise.amplitudes
        raw, xi = np.empty((2, 3, nx, ny)), np.empty((nx, ny))
        weno_noise.face_fluxes(prim, self.work[C:C + eq.N_COEF, G:G + nx, G:G + ny], z, noise.density / (dx * dy) * dt,
                               amp, raw, xi)
        band, _ = self.noise_band(noise)
        if band is not None:
            raw, xi = weno_noise.project(raw, band), weno_noise.project(xi, band)
        weno_noise.smoothness_floors(prim, float(np.max(amp)) / noise.particles_per_cell(self.grid, band),
                                     self.work[EW:EW + 4, G:G + nx, G:G + ny])
        fill(self.work[EW:EW + 4])
        return eq.OK, -1, weno_noise.limited_increment(u, raw, xi, dx, dy, out)
