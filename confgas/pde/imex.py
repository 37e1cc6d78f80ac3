"""IMEX Runge–Kutta solver for :class:`~confgas.pde.model.ConfinedGasPDE`, stepping in Fourier space.

Split ``du/ds = L0 (u - u_H) + [F(u, s) - L0 (u - u_H)]``.  ``L0`` is the linearisation of the
discretisation about the homogeneous state u_H = (1, 0, 0, 1/2) (docs/hydrodynamics.md, (2.18)–(2.20)
written for the conservative deviations, with the scheme's own Fourier symbols), a 4x4 block per
wavevector, treated implicitly; the rest is explicit.  The state is held as the spectrum of
u - u_H between tracker interrupts, so one stage costs one inverse transform of the state plus
one evaluation of the scheme's spectral rate (14 transforms for ``spectral``, see
:mod:`.spectral`), and the implicit stage solve is closed-form per wavevector: in the rotated basis
(rho, w_L, w_T, theta) the block splits into a longitudinal 3x3 (Cramer's rule) and the transverse
scalar (:func:`implicit_operator`).

Stabilisation of the explicit remainder (add and subtract).  Where local transport
coefficients differ from the homogeneous ones (dense or dilute, cold or hot regions), the
remainder holds an explicit diffusion ``div((nu(x) - nu0) grad)`` that can limit the step like an
explicit scheme.  Frozen coefficients, the test ``y' = -z y (implicit) + (1 - r) z y (explicit)``
(r = nu/nu0 the local-to-implicit ratio, z = dt nu0 k^2) has ``|R| <= 1`` for all z > 0
exactly when the scheme is stable whatever the grid:

* ARS(4,4,3), globally stiffly accurate: for every r in (0, 1.9] (sup_z |R| = 1, measured;
  unstable beyond z ~ 11 at r = 2, ~ 2.7 at r = 2.5);
* the Kennedy–Carpenter pairs, whose update adds an explicit stage undamped: only at r = 1; the
  stable range of z shrinks as r leaves 1 (ARK4: z < 875 at r = 1.1, 660 at 1.15, 46 at 1.2,
  145 at 0.9, 40 at 0.8, 31 at 0.7);
* the extrapolated IMEX Euler (:class:`Extrapolation`; every substep is globally stiffly
  accurate, R -> sum_j c_j (1 - r)^n_j as z -> oo): for every r in (0, 1.3] (order 4) and
  (0, 1.25] (order 5); r_max = 1.15 and 1.1.

So ``L0`` takes, instead of eta*_H and kappa*_H, ``eta0 = max(nu_max/r_max, nu_min)`` from the
range [nu_min, nu_max] of the kinematic viscosity visc/N of the state at the start of the step
(:meth:`confgas.pde.transport.LocalTransport.diffusivities`), and likewise kappa0 from the heat
diffusivity 2 cond/N (and the longitudinal eta0 + gamma0 from (visc + bulk)/N, docs/enskog.md), with
``r_max`` per tableau (:attr:`Tableau.r_max`: 1.5 for ARS(4,4,3), margin for the growth of nu within a
step; 1.15 and 1.1 for ext4 and ext5; 1.1 for ARK4, 1 for ARK3): all cells
then have r <= r_max, and a uniform state keeps L0 the exact linearisation.  ARS(4,4,3) and the
extrapolations are so unconditionally stable however the coefficients vary; the ARK pairs stay
stable for the large z of fine grids only while nu_max/nu_min stays close to 1 (smooth, nearly
homogeneous flows) (``tests/pde/test_pde_imex.py`` checks these statements).

Error control: each tableau has embedded weights (an extrapolation: T_K,K-1); the error
``dt sum_j (e_E,j FE_j + e_I,j FI_j)`` is filtered by ``(I - gamma dt L0)^-1`` for the ARS scheme
(whose embedded solution is not L-stable; the filter is Hairer & Wanner's, IV.8) and measured in
the max norm in physical space (absolute, on the O(1) scaled fields).  Steps follow
``dt_new = dt min(4, max(0.2, 0.9 err^(-1/(q+1))))`` with q the embedded order; rejected steps
do not grow.

Stabilisation of the density (add and subtract of a coefficient that is zero). The density has no
diffusion, and at large k its longitudinal mode relaxes only at the k-independent rate ~ T/nu (the
other modes at eta k^2, kappa k^2): explicit advection of the density at the top of the band by the
flow then limits the step to dt w k_max <~ 1.3-1.8, so ~N steps on an N^2 grid (measured: 143 steps
at 256^2, 292 at 512^2 for ext4 on the research-grid case, 89 at 128^2). ``L0`` therefore also
diffuses the density, ``d_rho lap min(1, |lap|/K_RHO^2)`` with ``d_rho = kappa0``, for the
extrapolations and ARS(4,4,3) (:attr:`Tableau.density_diffusion`), and the explicit remainder takes
it back: the equations are unchanged, and a W-method keeps its order for any L0 (the extrapolated
linearly implicit Euler expands in powers of h whatever L0, Hairer & Wanner IV.9). The advection of
a high-k density mode then enters each substep as h w k/(1 + h d_rho k^2) < w/(d_rho k), bounded
whatever h; the added and subtracted diffusion cancels in the stiff limit (r = 0 in the tests
above: |R| -> 1, marginal), and the physical relaxation ~ T/nu damps what is left. Below K_RHO =
5/l (wavelengths above ~1.3 l), where the advective limit does not bind, L0 stays the exact
linearisation, and the temporal error is that of the exact L0 (measured: the same steps and error
on 32^2 ... 512^2). Measured with the real solver: a zero-mean flow (modes of 0.2, box 10 l, 128^2)
at dt = 0.6 (dt w k_max ~ 3) blows up without it and stays bounded with it, and the research-grid
case then takes 39 ext5 steps on every grid from 32^2 to 512^2 (``tests/pde/test_pde_imex.py``,
``benchmarks/results/bench_pde_scale.md``).

Galilean frame. ``L0`` is the linearisation about the uniform state moving with the centre of mass
of the state at the start of the step (:func:`frame_velocity`), so a mean flow U is advected
implicitly (:func:`implicit_operator`); only the flow relative to it is explicit, and the rescaling
terms zeta*_H M/2, zeta*_H E, which are not Galilean-covariant (O(zeta*_H U), non-stiff; the map is
exact at zeta*_H = 0, tested). With the density diffusion, a uniform flow still limits the step, at
about 4x the old value (a grid-scale mode at k = 12.6 on a state moving at w = 0.25, 0.5, 1 grows
less than 10x in ten steps up to dt = 4.5, 1.6, 0.8 for ext4, against 0.4, 0.2, 0.1 with the exact
L0 about rest): the diffusion added to the density mode slows its implicit advection as much as
that of the relative flow (without it the frame alone keeps that mode bounded to dt >= 4.5 at w <=
1 for ext4: the density diffusion is the price of large steps in zero-mean flows, where the frame
does nothing).

Tableaux: ARS(4,4,3) of Ascher, Ruuth & Spiteri, Appl. Numer. Math. 25, 151 (1997), order 3,
with an embedded order-2 solution from its first four stages (minimal-norm weights); ARK3(2)4L[2]SA
and ARK4(3)6L[2]SA of Kennedy & Carpenter, Appl. Numer. Math. 44, 139 (2003), orders 3 and 4;
extrapolations ``ext4``, ``ext5`` of the linearly implicit Euler (Hairer & Wanner, IV.9, with the
constant L0 in place of the Jacobian), orders 4 and 5 with embedded orders 3 and 4.
"""

import functools
import math
from dataclasses import dataclass

import numpy as np
from numba import njit

SOLVER_NAME = "confgas-imex"   # py-pde registry name (unique to this package)
DEFAULT_TABLEAU = "ext5"       # unconditionally stable with the bounded L0, the fastest at 32^2-512^2 (docstring)
K_RHO = 5.0                    # [1/l] L0 diffuses the density at wavenumbers beyond ~K_RHO (docstring)
U_H = np.array([1.0, 0.0, 0.0, 0.5])


@dataclass(frozen=True)
class Tableau:
    """An IMEX Runge–Kutta tableau whose first stage is explicit and whose implicit diagonal is
    constant (gamma); ``b_*`` None means the update is the last stage (stiffly accurate)."""

    name: str
    order: int
    embedded_order: int
    a_ex: np.ndarray
    a_im: np.ndarray
    b_ex: np.ndarray | None
    b_im: np.ndarray | None
    e_ex: np.ndarray     # update weights minus embedded weights
    e_im: np.ndarray
    filter_error: bool   # filter the error estimate by (I - gamma dt L0)^-1
    r_max: float         # largest local/implicit coefficient ratio with a large stable z (docstring)
    density_diffusion: bool = False   # L0 diffuses the density (docstring; ARS(4,4,3) yes, ARK no: r = 0)

    @property
    def c(self):
        return self.a_ex.sum(axis=1)

    @property
    def gamma(self):
        return float(self.a_im[1, 1])

    @property
    def stages(self):
        return len(self.a_ex)

    def weights(self):
        """(explicit, implicit) update weights."""
        return (self.a_ex[-1] if self.b_ex is None else self.b_ex,
                self.a_im[-1] if self.b_im is None else self.b_im)


@dataclass(frozen=True)
class Extrapolation:
    """Extrapolated IMEX Euler of order ``order`` (an IMEX Runge–Kutta method in its own right):
    substep counts n_j = 1 ... order over one step, each substep the linearly implicit Euler
    ``x <- x + h (I - h L0)^-1 F(x)``, and Aitken–Neville extrapolation in h (the error of the
    IMEX Euler expands in powers of h) to T_KK; the embedded solution is T_K,K-1.  Stages
    (right-hand sides) per step: 1 + sum(n_j - 1), as the first substep of every sequence starts
    from the same rate F(x0); implicit solves: sum n_j."""

    name: str
    order: int
    r_max: float         # largest local/implicit coefficient ratio with |R| <= 1 for all z (docstring)
    density_diffusion: bool = True    # L0 diffuses the density (docstring)

    @property
    def embedded_order(self):
        return self.order - 1

    @property
    def substeps(self):
        return tuple(range(1, self.order + 1))


TABLEAUX = {}


def _register(t: Tableau | Extrapolation):
    TABLEAUX[t.name] = t


def _ars443():
    a_im = np.array([[0, 0, 0, 0, 0], [0, 1 / 2, 0, 0, 0], [0, 1 / 6, 1 / 2, 0, 0],
                     [0, -1 / 2, 1 / 2, 1 / 2, 0], [0, 3 / 2, -3 / 2, 1 / 2, 1 / 2]])
    a_ex = np.array([[0, 0, 0, 0, 0], [1 / 2, 0, 0, 0, 0], [11 / 18, 1 / 18, 0, 0, 0],
                     [5 / 6, -5 / 6, 1 / 2, 0, 0], [1 / 4, 7 / 4, 3 / 4, -7 / 4, 0]])
    c = a_ex.sum(axis=1)

    def order2(stages):   # minimal-norm weights on these stages with sum 1 and sum b c = 1/2
        m = np.array([np.ones(len(stages)), c[stages]])
        w = np.zeros(len(c))
        w[stages] = m.T @ np.linalg.solve(m @ m.T, [1.0, 0.5])
        return w

    return Tableau("ars443", 3, 2, a_ex, a_im, None, None, a_ex[-1] - order2([0, 1, 2, 3]),
                   a_im[-1] - order2([1, 2, 3]), True, 1.5, density_diffusion=True)


def _kennedy_carpenter(name, order, r_max, a_ex, a_im_low, gamma, b, b_hat):
    s = len(b)
    a_e = np.zeros((s, s))
    a_i = np.zeros((s, s))
    for i, row in enumerate(a_ex, start=1):
        a_e[i, :i] = row
    for i, row in enumerate(a_im_low, start=1):
        a_i[i, :i] = row
        a_i[i, i] = gamma
    a_i[-1, :-1], a_i[-1, -1] = b[:-1], gamma     # stiffly accurate implicit part
    b, b_hat = np.array(b), np.array(b_hat)
    return Tableau(name, order, order - 1, a_e, a_i, b, b, b - b_hat, b - b_hat, False, r_max)


_register(_ars443())
_register(_kennedy_carpenter(
    "ark3", 3, 1.0,
    [[1767732205903 / 2027836641118],
     [5535828885825 / 10492691773637, 788022342437 / 10882634858940],
     [6485989280629 / 16251701735622, -4246266847089 / 9704473918619, 10755448449292 / 10357097424841]],
    [[0.4358665215084589994160194511935568425293],
     [0.2576482460664272457999960162840797092643, -0.09351476757488624521601546747763655179361]],
    0.4358665215084589994160194511935568425293,
    [1471266399579 / 7840856788654, -4482444167858 / 7529755066697, 11266239266428 / 11593286722821,
     1767732205903 / 4055673282236],
    [2756255671327 / 12835298489170, -10771552573575 / 22201958757719, 9247589265047 / 10645013368117,
     2193209047091 / 5459859503100]))
_register(_kennedy_carpenter(
    "ark4", 4, 1.1,
    [[1 / 2], [13861 / 62500, 6889 / 62500],
     [-116923316275 / 2393684061468, -2731218467317 / 15368042101831, 9408046702089 / 11113171139209],
     [-451086348788 / 2902428689909, -2682348792572 / 7519795681897, 12662868775082 / 11960479115383,
      3355817975965 / 11060851509271],
     [647845179188 / 3216320057751, 73281519250 / 8382639484533, 552539513391 / 3454668386233,
      3354512671639 / 8306763924573, 4040 / 17871]],
    [[1 / 4], [8611 / 62500, -1743 / 31250], [5012029 / 34652500, -654441 / 2922500, 174375 / 388108],
     [15267082809 / 155376265600, -71443401 / 120774400, 730878875 / 902184768, 2285395 / 8070912]],
    1 / 4,
    [82889 / 524892, 0, 15625 / 83664, 69875 / 102672, -2260 / 8211, 1 / 4],
    [4586570599 / 29645900160, 0, 178811875 / 945068544, 814220225 / 1159782912, -3700637 / 11593932,
     61727 / 225920]))

for _order, _r_max in ((4, 1.15), (5, 1.1)):       # |R| <= 1 for all z up to r = 1.3, 1.25 (docstring)
    _register(Extrapolation(f"ext{_order}", _order, _r_max))


# ------------------------------------------------------------------ the implicit operator
def operator_symbols(disc):
    """(gk, ex, ey, lap, pc, mask) of a discretisation: its first-derivative symbols are
    (gx, gy) = i gk (ex, ey) with (ex, ey) a real unit vector (the longitudinal direction; (1, 0)
    where gk = 0), the Laplacian ``lap`` and the pressure-coupling term ``pc`` (:func:`longitudinal_block`)."""
    gx, gy, lap, pc = disc.symbols()
    kx, ky = np.broadcast_arrays(np.imag(gx), np.imag(gy))
    gk = np.hypot(kx, ky)
    safe = np.where(gk > 0, gk, 1.0)
    ex, ey = np.where(gk > 0, kx / safe, 1.0), np.where(gk > 0, ky / safe, 0.0)
    return tuple(np.ascontiguousarray(np.broadcast_to(v, gk.shape), dtype=float)
                 for v in (gk, ex, ey, lap, pc, disc.mask))


@njit(cache=True)
def longitudinal_block(gk, lap, pc, c, a):
    """L on (rho, w_L, theta) at one wavevector, w_L = e.w the longitudinal velocity: (2.18)–(2.20)
    with the discretisation's symbols (gradient i gk e, Laplacian ``lap``) plus its
    pressure-coupling term ``pc (rho + theta)/2`` in d rho/ds (zero if spectral,
    :func:`confgas.pde.fd.symbols`) and a density diffusion ``d_rho lap min(1, |lap|/K_RHO^2) rho``
    (not in the equations: the stepper's stabilisation, module docstring); ``c`` = (zeta, eta,
    kappa, mu, zeta1, psi, d_rho, U_x, U_y, gamma, C_n, C_T, p*, (1 + beta) zeta), the last five those of the
    Enskog gas (docs/enskog.md#linear-equations; 0, 1, 1, 1, zeta dilute).  The transverse w_T = e_perp.w
    decouples with rate zeta/2 + eta lap."""
    z, eta, kap, mu, z1, psi, d_rho = c[0], c[1], c[2], c[3], c[4], c[5], c[6]
    gamma, c_n, c_t, pres, z_rho = c[9], c[10], c[11], c[12], c[13]
    ig = 1j * gk
    a[0, 0], a[0, 1], a[0, 2] = 0.5 * pc + d_rho * lap * min(1.0, -lap / K_RHO ** 2), -ig, 0.5 * pc
    a[1, 0], a[1, 1], a[1, 2] = -0.5 * ig * c_n, 0.5 * z + (eta + gamma) * lap, -0.5 * ig * c_t
    a[2, 0], a[2, 1], a[2, 2] = mu * lap - z_rho, -(pres + z1) * ig, kap * lap - psi


@njit(cache=True)
def implicit_operator(gk, ex, ey, lap, pc, mask, c, h, x, out, add=0.0):
    """Per wavevector, on the conservative deviations (dN, dM, dE) from the uniform state moving
    at the frame velocity U = (c[7], c[8]): ``y = L0 x`` if h == 0, else ``y = (I - h L0)^-1 x``,
    with L0 = P_U (B - i k.U) P_U^-1, B the block of :func:`longitudinal_block` plus the transverse
    scalar in (rho, w_L, w_T, theta) and P_U the Galilean map dN = rho, dM = w + U rho,
    dE = (rho + theta)/2 + U.w + |U|^2 rho/2 (Cramer's rule on the longitudinal 3x3 block); the
    identity (h > 0) or 0 (h == 0) outside ``mask``.  ``out = y``, or with ``add`` != 0, ``out += add y``."""
    ux, uy = c[7], c[8]
    u2 = ux * ux + uy * uy
    for i in range(x.shape[1]):
        a = np.empty((3, 3), dtype=np.complex128)
        for j in range(x.shape[2]):
            if mask[i, j] == 0.0:
                for p in range(4):
                    y = x[p, i, j] if h > 0.0 else 0.0
                    out[p, i, j] = out[p, i, j] + add * y if add != 0.0 else y
                continue
            longitudinal_block(gk[i, j], lap[i, j], pc[i, j], c, a)
            e0, e1 = ex[i, j], ey[i, j]
            shift = -1j * gk[i, j] * (e0 * ux + e1 * uy)       # advection by U
            a[0, 0] += shift
            a[1, 1] += shift
            a[2, 2] += shift
            rho = x[0, i, j]
            wx, wy = x[1, i, j] - ux * rho, x[2, i, j] - uy * rho
            th = 2.0 * (x[3, i, j] - ux * wx - uy * wy - 0.5 * u2 * rho) - rho
            wl, wt = e0 * wx + e1 * wy, e0 * wy - e1 * wx
            dw = 0.5 * c[0] + c[1] * lap[i, j] + shift
            if h == 0.0:
                y0 = a[0, 0] * rho + a[0, 1] * wl + a[0, 2] * th
                y1 = a[1, 0] * rho + a[1, 1] * wl + a[1, 2] * th
                y2 = a[2, 0] * rho + a[2, 1] * wl + a[2, 2] * th
                yt = dw * wt
            else:
                m00, m01, m02 = 1.0 - h * a[0, 0], -h * a[0, 1], -h * a[0, 2]
                m10, m11, m12 = -h * a[1, 0], 1.0 - h * a[1, 1], -h * a[1, 2]
                m20, m21, m22 = -h * a[2, 0], -h * a[2, 1], 1.0 - h * a[2, 2]
                c00, c01, c02 = m11 * m22 - m12 * m21, m12 * m20 - m10 * m22, m10 * m21 - m11 * m20
                inv = 1.0 / (m00 * c00 + m01 * c01 + m02 * c02)
                y0 = (c00 * rho + (m02 * m21 - m01 * m22) * wl + (m01 * m12 - m02 * m11) * th) * inv
                y1 = (c01 * rho + (m00 * m22 - m02 * m20) * wl + (m02 * m10 - m00 * m12) * th) * inv
                y2 = (c02 * rho + (m01 * m20 - m00 * m21) * wl + (m00 * m11 - m01 * m10) * th) * inv
                yt = wt / (1.0 - h * dw)
            vx, vy = e0 * y1 - e1 * yt, e1 * y1 + e0 * yt
            v0, v1, v2 = y0, vx + ux * y0, vy + uy * y0
            v3 = 0.5 * (y0 + y2) + ux * vx + uy * vy + 0.5 * u2 * y0
            if add != 0.0:
                v0, v1 = out[0, i, j] + add * v0, out[1, i, j] + add * v1
                v2, v3 = out[2, i, j] + add * v2, out[3, i, j] + add * v3
            out[0, i, j], out[1, i, j], out[2, i, j], out[3, i, j] = v0, v1, v2, v3


@njit(cache=True)
def combine(x0, base, h, w_ex, w_im, fe, fi, n, out):
    """out = base x0 + h sum_{j<n} (w_ex[j] fe[j] + w_im[j] fi[j]), in one pass over memory
    (zero weights skip their arrays)."""
    for p in range(out.shape[1]):
        for f in range(out.shape[0]):
            for q in range(out.shape[2]):
                acc = base * x0[f, p, q]
                for j in range(n):
                    if w_ex[j] != 0.0:
                        acc += (h * w_ex[j]) * fe[j, f, p, q]
                    if w_im[j] != 0.0:
                        acc += (h * w_im[j]) * fi[j, f, p, q]
                out[f, p, q] = acc


@njit(cache=True)
def extrapolate(a, b, f, out):
    """out = a + f (a - b) in one pass (a step of the Aitken–Neville table of :class:`ExtrapolationStepper`)."""
    for p in range(out.shape[0]):
        for q in range(out.shape[1]):
            for r in range(out.shape[2]):
                v = a[p, q, r]
                out[p, q, r] = v + f * (v - b[p, q, r])


def operator_rates(pde, s, bounds=None, r_max=1.0, density_diffusion=False, frame=(0.0, 0.0)):
    """Coefficients (zeta, eta0, kappa0, mu, zeta1, psi, d_rho, U_x, U_y, gamma0, C_n, C_T, p*, (1 + beta) zeta)
    of L0 at Delta*_H(s) (:func:`longitudinal_block`), the exact linearisation about rest (d_rho = 0, U = 0) by
    default; with ``bounds`` = (nu_min, nu_max, chi_min, chi_max, lam_min, lam_max) of the state's kinematic
    viscosity, heat diffusivity and longitudinal viscosity
    (:meth:`~confgas.pde.transport.LocalTransport.diffusivities`), ``eta0 = max(nu_max/r_max, nu_min)``,
    likewise kappa0 and the longitudinal ``eta0 + gamma0``; with
    ``density_diffusion`` d_rho = kappa0, and ``frame`` the velocity U of the frame (module docstring)."""
    r = pde.homogeneous_rates(s)
    eta, kappa, gamma = r["eta"], r["kappa"], r["bulk_viscosity"]
    if bounds is not None:
        nu_lo, nu_hi, chi_lo, chi_hi, lam_lo, lam_hi = bounds
        eta, kappa = max(nu_hi / r_max, nu_lo), max(chi_hi / r_max, chi_lo)
        gamma = max(max(lam_hi / r_max, lam_lo) - eta, 0.0)
    d_rho = kappa if density_diffusion else 0.0
    return np.array([r["zeta"], eta, kappa, r["mu"], r["zeta1"], r["psi"], d_rho, *frame,
                     gamma, r["c_n"], r["c_t"], r["pressure"], (1 + r["beta"]) * r["zeta"]])


def frame_velocity(u):
    """Velocity of the centre of mass of the conservative state ``u``: total momentum / mass."""
    mass = u[0].sum()
    return u[1].sum() / mass, u[2].sum() / mass


# ------------------------------------------------------------------ the stepper
class Stepper:
    """One IMEX step in Fourier space of ``pde`` on ``grid`` with ``tableau`` (module docstring):
    :meth:`begin` from a state, then :meth:`attempt` with a step size (again after a rejection).
    Memory: the stage rates, 2 x stages x 4 complex spectra (~64 s N^2 bytes on an N^2 grid)."""

    def __init__(self, pde, grid, tableau: Tableau):
        self.pde, self.grid, self.tab = pde, grid, tableau
        self.disc = pde.discretisation(grid)
        self.symbols = operator_symbols(self.disc)
        self._setup((4, *self.symbols[0].shape))

    def _setup(self, shape):
        tableau = self.tab
        self.fe = np.zeros((tableau.stages, *shape), dtype=complex)
        self.fi = np.zeros((tableau.stages, *shape), dtype=complex)
        b_ex, _ = tableau.weights()
        # the explicit stage rates that are ever used
        self.need_fe = [bool(np.any(tableau.a_ex[:, j]) or b_ex[j] or tableau.e_ex[j]) for j in range(tableau.stages)]

    def begin(self, x0, u0, t):
        """Start a step from the spectrum ``x0`` of u0 - u_H at time ``t``: the rate of the first
        (explicit) stage, which does not depend on dt, and the coefficients (zeta, eta0, kappa0,
        mu, zeta1, psi) of L0 (module docstring).  An unphysical ``u0`` raises
        :class:`~confgas.errors.UnphysicalStateError`."""
        pde = self.pde
        rate0 = np.empty_like(x0)
        if not pde.rate_hat(self.disc, u0, x0, t, rate0):
            pde.check(u0, t, self.grid)
            raise pde.stage_failure("at the start of a step")
        bounds = self.disc.transport.diffusivities(u0, pde.delta_h(t))
        coef = operator_rates(pde, t, bounds, self.tab.r_max, self.tab.density_diffusion, frame_velocity(u0))
        self._start = (x0, u0, t, coef)
        self._first_rate(rate0)

    def _first_rate(self, rate0):
        x0, coef = self._start[0], self._start[3]
        implicit_operator(*self.symbols, coef, 0.0, x0, self.fi[0])      # L0 x0: FE_0 = F(u0) - L0 x0
        self.fe[0] = rate0 - self.fi[0]

    def attempt(self, dt):
        """One step of size ``dt`` from :meth:`begin`'s state: ``(x_new, u_new, error)``, error NaN
        (and x_new, u_new None) if a stage went unphysical."""
        tab, disc, fe, fi = self.tab, self.disc, self.fe, self.fi
        x0, u0, t, coef = self._start
        gdt = tab.gamma * dt
        r, x, rate = np.empty_like(x0), np.empty_like(x0), np.empty_like(x0)
        for i in range(1, tab.stages):
            combine(x0, 1.0, dt, tab.a_ex[i], tab.a_im[i], fe, fi, i, r)
            implicit_operator(*self.symbols, coef, gdt, r, x)
            np.subtract(x, r, out=fi[i])
            fi[i] /= gdt
            u = disc.state(x)
            if self.need_fe[i]:
                if not self.pde.rate_hat(disc, u, x, t + tab.c[i] * dt, rate):
                    return None, None, math.nan
                np.subtract(rate, fi[i], out=fe[i])
        if tab.b_ex is None:
            x_new, u_new = x, u
        else:
            x_new = np.empty_like(x0)
            combine(x0, 1.0, dt, *tab.weights(), fe, fi, tab.stages, x_new)
            u_new = disc.state(x_new)
        err = np.empty_like(x0)
        combine(x0, 0.0, dt, tab.e_ex, tab.e_im, fe, fi, tab.stages, err)
        if tab.filter_error:
            implicit_operator(*self.symbols, coef, gdt, err, r)
            err = r
        return x_new, u_new, float(np.abs(disc.ifft(err, disc.band)).max())


class ExtrapolationStepper(Stepper):
    """:class:`Stepper` for an :class:`Extrapolation` method.  Memory: the table row, K + 3
    complex spectra of 4 fields (~(16 K + 48) N^2 bytes on an N^2 grid)."""

    def _setup(self, shape):
        self.rate0 = None           # F(x0), set by begin (the extrapolation stores no stage rates)

    def _first_rate(self, rate0):
        self.rate0 = rate0

    def attempt(self, dt):
        """As :meth:`Stepper.attempt`: T_KK, and the error T_KK - T_K,K-1 in the max norm."""
        disc, pde, symbols = self.disc, self.pde, self.symbols
        x0, _, t, coef = self._start
        seq = self.tab.substeps
        rate, row = np.empty_like(x0), []
        for j, n in enumerate(seq):
            h = dt / n
            x = x0.copy()
            for m in range(n):
                if m == 0:
                    rate_m = self.rate0
                else:
                    if not pde.rate_hat(disc, disc.state(x), x, t + m * h, rate):
                        return None, None, math.nan
                    rate_m = rate
                implicit_operator(*symbols, coef, h, rate_m, x, h)     # x += h (I - h L0)^-1 F(x)
            new = [x]                         # Aitken–Neville: row j of T_{j,k}, from row j - 1
            for k in range(1, j + 1):
                new.append(np.empty_like(x))
                extrapolate(new[k - 1], row[k - 1], 1.0 / (n / seq[j - k] - 1.0), new[k])
            row = new
        x_new, err = row[-1], row[-1] - row[-2]
        return x_new, disc.state(x_new), float(np.abs(disc.ifft(err, disc.band)).max())


def next_step(dt, err_rel, order):
    """The step-size controller of the module docstring."""
    if not math.isfinite(err_rel):
        return 0.25 * dt
    fac = 0.9 * err_rel ** (-1.0 / (order + 1)) if err_rel > 0 else 4.0
    return dt * min(4.0, max(0.2, fac))


@functools.cache
def solver_class():
    """The py-pde solver class ``"confgas-imex"``.  Created on first use: py-pde registers every
    solver class when it is defined, and importing confgas must not change py-pde's registry."""
    from pde.solvers.base import AdaptiveSolverBase
    from pde.tools.math import OnlineStatistics

    class IMEXSolver(AdaptiveSolverBase):
        """IMEX Runge–Kutta in Fourier space for :class:`~confgas.pde.model.ConfinedGasPDE`
        (:mod:`confgas.pde.imex`).

        Args:
            pde: the :class:`~confgas.pde.model.ConfinedGasPDE`.
            backend: only ``"numpy"`` (the kernels are compiled by themselves).
            adaptive: adapt the step to ``tolerance`` (absolute max-norm error per step).
            tolerance: error per step for adaptive stepping.
            tableau: ``"ext5"`` (:data:`DEFAULT_TABLEAU`), ``"ext4"``, ``"ars443"``, ``"ark3"`` or
                ``"ark4"`` (:data:`TABLEAUX`).
        """

        name = SOLVER_NAME
        dt_min = 1e-10

        def __init__(self, pde, *, backend="numpy", adaptive=True, tolerance=1e-8, tableau=DEFAULT_TABLEAU):
            if not hasattr(pde, "rate_hat"):
                raise ValueError(f'solver "{SOLVER_NAME}" solves confgas.pde.ConfinedGasPDE only, '
                                 f"not {type(pde).__name__}")
            if tableau not in TABLEAUX:
                raise ValueError(f"tableau = {tableau!r} must be one of {sorted(TABLEAUX)}")
            super().__init__(pde, backend="numpy", adaptive=adaptive, tolerance=tolerance)
            self.tableau = TABLEAUX[tableau]
            self.info["tableau"] = tableau

        def _make_inner_stepper(self, state):
            kind = ExtrapolationStepper if isinstance(self.tableau, Extrapolation) else Stepper
            stepper = kind(self.pde, state.grid, self.tableau)
            disc, pde, grid = stepper.disc, self.pde, state.grid
            self.info["dt_adaptive"] = self.adaptive
            self.info["dt_statistics"] = OnlineStatistics()
            self.info.setdefault("rejected", 0)

            def inner(state_data, t_start, t_end):
                u = np.array(state_data)
                x = disc.deviation_spectrum(u)
                t, dt = t_start, float(self.info["dt"])
                if self.adaptive:
                    while t_end - t > 1e-12 * max(1.0, abs(t_end)):
                        stepper.begin(x, u, t)
                        while True:
                            dt_step = min(dt, t_end - t)
                            x_new, u_new, err = stepper.attempt(dt_step)
                            err_rel = err / self.tolerance
                            dt = next_step(dt_step, err_rel, self.tableau.embedded_order)
                            if err_rel <= 1.0:
                                break
                            self.info["rejected"] += 1
                            if dt < self.dt_min:
                                raise pde.stage_failure(f"the step size control gave up (dt < {self.dt_min:g})")
                        x, u, t = x_new, u_new, t + dt_step
                        self.info["steps"] += 1
                        self.info["dt_statistics"].add(dt_step)
                        pde.last_rhs_failure = None
                    self.info["dt"] = dt
                else:
                    steps = max(1, round((t_end - t_start) / dt))
                    for _ in range(steps):
                        stepper.begin(x, u, t)
                        x, u, _ = stepper.attempt(dt)
                        if x is None:
                            raise pde.stage_failure(f"fixed time step dt = {dt:g}")
                        t += dt
                    self.info["steps"] += steps
                pde.check(u, t, grid)
                state_data[...] = u
                return t

            return inner

    return IMEXSolver
