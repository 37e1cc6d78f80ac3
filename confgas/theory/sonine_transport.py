"""Navier–Stokes coefficients from K-term Sonine solutions of the Chapman–Enskog equations.

First order in gradients (docs/theory.md#transport-equations), in reduced form (``Phi`` the reduced f1 part, ``d/ds``
along
the homogeneous trajectory, ``F = phi h``, ``h = 1 + sum_j a_j L_j`` the homogeneous
distribution, ``L*`` the linearised operator built on it):

    shear:  dC/ds + zeta* (3/2 + c.d_c/2) C + L* C = 2 D_ij(c) phi (h' - h)
    grad T: dA/ds + zeta* (1 + c.d_c/2) A - (zeta*/2 - (Delta*/2) dzeta*/dDelta*) A + L* A
                = c_i phi [h + x (h' - h) - (h' - h) + (Delta*/2) sum_j p_j L_j]
    grad n: dB/ds + zeta* (1 + c.d_c/2) B - zeta* A + L* B = -c_i phi h'

(``x = c^2``, ``h' = dh/dx``, ``p_j = da_j/dDelta*``, ``D_ij = c_i c_j - delta_ij x/2``).  The
trial functions are ``C = D_ij phi sum_k e_k L_k^(2)(x)`` (k = 0..K-1) and ``A, B = c_i phi
sum_k e_k L_k^(1)(x)`` (k = 1..K; k = 0 would carry momentum); projecting on the same functions
gives linear ODEs ``G de/ds = s - zeta* N e - Lambda e (+ ...)`` in the coefficients, and

    eta* = -(1/4) sum_ij int D_ij C_ij,   kappa* = -(1/2) sum_i int x c_i A_i,   mu* = same with B.

K = 1 reproduces the seed's (ap.6)–(ap.8) with the collision frequencies of docs/theory.md#collision-frequencies
(tested).
``L*`` and ``G, N`` are exact quadratures (:mod:`confgas.theory.collision_integrals`); ``Lambda``
is linear in the a_j (as in docs/theory.md#collision-frequencies).  :class:`SonineCE` holds the projected matrices of
one
alpha as polynomials in Delta*.
"""

from functools import cache

import numpy as np
from numpy.polynomial import laguerre
from numpy.polynomial import polynomial as P
from scipy.special import genlaguerre

from ..params import check_alpha, check_int
from . import closed_forms as cf
from . import collision_integrals as ci
from . import normal_solutions as ns

SECTORS = ("shear", "heat")
K_MAX = 3
N_NODES = 14   # one-particle rule: exact for degree <= 27 per component (all G, N, sources here)


def _nodes(K, n_a):
    """Two-particle rule exact for these integrands: test and trial of degree <= 2K + 1, h of
    degree 2(n_a + 1), i.e. total degree <= 4K + 2 n_a + 4 per component (< 2n)."""
    return 2 * K + n_a + 3


def _genlag(k, a):
    """Coefficients (lowest first) of the generalised Laguerre polynomial L_k^(a)(x)."""
    return np.array(genlaguerre(k, a).coeffs[::-1], dtype=float)


def _sonine(k):
    return laguerre.lag2poly(np.eye(k + 1)[k])


def radial_parts(sector, K):
    """The radial polynomials of the trial/test functions of a sector (coefficients in x)."""
    if sector == "shear":
        return [_genlag(k, 2) for k in range(K)]
    return [_genlag(k, 1) for k in range(1, K + 1)]


def tensor(sector, cx, cy):
    """The angular factor: D_ij components (xx, xy, yx, yy) or c_i components (x, y)."""
    if sector == "shear":
        dxx = 0.5 * (cx * cx - cy * cy)
        dxy = cx * cy
        return [dxx, dxy, dxy, -1.0 * dxx]
    return [cx, cy]


def _trial(sector, poly, cx, cy):
    x = cx * cx + cy * cy
    r = ci.radial(poly, x)
    return [t * r for t in tensor(sector, cx, cy)]


def _one(f):
    return ci.one_particle(f, N_NODES)


@cache
def one_particle_matrices(sector, K):
    """Gram G, scaling N (without the zeta* factor) and flux weights ell of a sector."""
    polys = radial_parts(sector, K)
    m = 2 if sector == "shear" else 1     # degree of the angular factor
    r = 1.5 if sector == "shear" else 1.0
    G = np.array([[_one(lambda cx, cy, p=p, q=q: sum(
        a * b for a, b in zip(_trial(sector, p, cx, cy), _trial(sector, q, cx, cy)))) for q in polys] for p in polys])
    # int psi c.d_c chi = -int chi (2 psi + c.d_c psi),  c.d_c (T P(x)) = T (m P + 2 x P')
    def euler(p):
        return P.polyadd((2 + m) * p, 2 * P.polymulx(P.polyder(p)))

    S = np.array([[_one(lambda cx, cy, p=p, q=q: sum(
        a * b for a, b in zip(_trial(sector, euler(p), cx, cy), _trial(sector, q, cx, cy)))) for q in polys]
        for p in polys])
    N = r * G - 0.5 * S
    test = np.array([1.0]) if sector == "shear" else np.array([0.0, 1.0])   # D_ij or c_i x
    ell = np.array([_one(lambda cx, cy, q=q: sum(
        a * b for a, b in zip(_trial(sector, test, cx, cy), _trial(sector, q, cx, cy)))) for q in polys])
    ell *= -0.25 if sector == "shear" else -0.5
    return G, N, ell


def _h_polys(n_a):
    return [np.array([1.0])] + [_sonine(j) for j in range(2, n_a + 2)]


@cache
def collision_matrices(sector, K, n_a):
    """Lambda^(j)[k', k] (polynomials in beta, Delta*) with Lambda = sum_j a_j Lambda^(j), a_0 = 1:
    -<psi_k' | h_j(c1) chi_k(c2) + chi_k(c1) h_j(c2)>."""
    polys = radial_parts(sector, K)
    out = np.empty((n_a + 1, K, K), dtype=object)
    for kp, p in enumerate(polys):
        weights = []
        for h in _h_polys(n_a):
            for q in polys:
                weights.append(lambda x1, y1, x2, y2, h=h, q=q: [
                    ci.radial(h, x1 * x1 + y1 * y1) * b + a * ci.radial(h, x2 * x2 + y2 * y2)
                    for a, b in zip(_trial(sector, q, x1, y1), _trial(sector, q, x2, y2))])
        coefs = ci.collision_moments(lambda cx, cy, p=p: _trial(sector, p, cx, cy), weights, _nodes(K, n_a))
        for idx, c in enumerate(coefs):
            j, k = divmod(idx, K)
            out[j, kp, k] = -c
    return out


@cache
def source_vectors(sector, K, n_a):
    """Source projections, linear in a_j (and p_j for grad T): returns arrays
    (s_a[j, k'], s_p[j, k'] or None, s_B[j, k'] or None) with a_0 = 1."""
    polys = radial_parts(sector, K)
    hs = _h_polys(n_a)

    def project(radial_source):
        return np.array([_one(lambda cx, cy, p=p: sum(
            a * b for a, b in zip(_trial(sector, p, cx, cy), _trial(sector, radial_source, cx, cy))))
            for p in polys])

    if sector == "shear":
        return np.array([project(2 * P.polysub(P.polyder(h), h)) for h in hs]), None, None
    # grad T: h + x (h' - h) - (h' - h);  Delta*/2 p_j L_j;  grad n: -h'
    s_a = np.array([project(P.polysub(P.polyadd(h, P.polymulx(P.polysub(P.polyder(h), h))),
                                      P.polysub(P.polyder(h), h))) for h in hs])
    s_p = np.array([project(0.5 * _sonine(j)) for j in range(2, n_a + 2)])
    s_b = np.array([project(-P.polyder(h)) if len(h) > 1 else np.zeros(K) for h in hs])
    return s_a, s_p, s_b


def _collapse(coef, alpha):
    """Polynomial in Delta* of a (beta, Delta*) polynomial at fixed alpha."""
    return P.polyval((1 + alpha) / 2, coef)   # sums C[r, q] beta^r over r -> coefficients in Delta*


class SonineCE:
    """Projected Chapman–Enskog equations of one alpha with K Sonine terms per sector, on a
    homogeneous distribution with coefficients a_2..a_{n_a+1}."""

    def __init__(self, alpha, K, n_a=1):
        self.alpha = check_alpha(alpha)
        self.K = check_int("sonine (number of Sonine terms)", K, 1, K_MAX)
        self.n_a = check_int("n_a (homogeneous Sonine coefficients)", n_a, 1, 2)
        self.one = {s: one_particle_matrices(s, K) for s in SECTORS}
        self.src = {s: source_vectors(s, K, n_a) for s in SECTORS}
        self._lam = {}
        for s in SECTORS:
            C = collision_matrices(s, K, n_a)
            deg = max(c.shape[1] for c in C.flat)
            arr = np.zeros(C.shape + (deg,))
            for idx, c in np.ndenumerate(C):
                d = _collapse(c, self.alpha)
                arr[idx + (slice(0, len(d)),)] = d
            self._lam[s] = arr

    def collision(self, sector, d, a):
        """Lambda(Delta*, a) of a sector, (K, K)."""
        lam = P.polyval(d, np.moveaxis(self._lam[sector], -1, 0))
        return lam[0] + np.tensordot(np.asarray(a, dtype=float), lam[1:], axes=1)

    def rates(self, d, a, p, zeta, dzeta, e_eta, e_a, e_b):
        """d/ds of the coefficient vectors (shear, grad T, grad n) at Delta* with homogeneous
        a, p = da/dDelta*, zeta*, and the total dzeta*/dDelta*."""
        av = np.concatenate([[1.0], a])
        G, N, _ = self.one["shear"]
        s = av @ self.src["shear"][0]
        de_eta = np.linalg.solve(G, s - zeta * N @ e_eta - self.collision("shear", d, a) @ e_eta)
        G, N, _ = self.one["heat"]
        s_a, s_p, s_b = self.src["heat"]
        lam = self.collision("heat", d, a)
        rhs_a = av @ s_a + d * np.asarray(p) @ s_p - zeta * N @ e_a + (zeta / 2 - d * dzeta / 2) * G @ e_a - lam @ e_a
        rhs_b = av @ s_b - zeta * N @ e_b + zeta * G @ e_a - lam @ e_b
        return de_eta, np.linalg.solve(G, rhs_a), np.linalg.solve(G, rhs_b)

    def fixed_point(self, d, a, p, zeta, dzeta):
        """Coefficient vectors with zero rates (HCS, the steady state, the heating-branch start)."""
        av = np.concatenate([[1.0], a])
        G, N, _ = self.one["shear"]
        e_eta = np.linalg.solve(zeta * N + self.collision("shear", d, a), av @ self.src["shear"][0])
        G, N, _ = self.one["heat"]
        s_a, s_p, s_b = self.src["heat"]
        M = zeta * N - (zeta / 2 - d * dzeta / 2) * G + self.collision("heat", d, a)
        e_a = np.linalg.solve(M, av @ s_a + d * np.asarray(p) @ s_p)
        e_b = np.linalg.solve(zeta * N + self.collision("heat", d, a), av @ s_b + zeta * G @ e_a)
        return e_eta, e_a, e_b

    def coefficients(self, e_eta, e_a, e_b):
        """(eta*, kappa*, mu*) from the coefficient vectors."""
        return (float(self.one["shear"][2] @ e_eta), float(self.one["heat"][2] @ e_a),
                float(self.one["heat"][2] @ e_b))


def steady_eta(alpha, K_hom=3, terms=3) -> float:
    """eta*_st with the homogeneous a_2..a_{K_hom} of :func:`confgas.theory.sonine.steady_state`
    and ``terms`` Sonine terms (zeta* = 0: the shear equation is algebraic, L* C = source)."""
    from .sonine import steady_state

    st = steady_state(alpha, K_hom)
    ce = SonineCE(alpha, terms, K_hom - 1)
    e_eta = ce.fixed_point(st.delta_star, st.a, np.zeros(K_hom - 1), 0.0, 0.0)[0]
    return ce.coefficients(e_eta, np.zeros(terms), np.zeros(terms))[0]


class ExtendedNormalSolution:
    """The normal-solution ODE of docs/theory.md#normal-solutions extended by the K-term coefficient vectors.

    State: the six fields of :mod:`confgas.theory.normal_solutions` (a2, p, eta, kappa, mu, eps,
    whose eta, kappa, mu stay the first-Sonine ones) followed by ``e_eta, e_A, e_B`` (K each).
    The homogeneous state is the seed's first-Sonine one (a2, p); :meth:`project` maps a state to
    the six fields with eta*, kappa*, mu* from the K-term solution.
    """

    def __init__(self, alpha, K):
        self.ce = SonineCE(alpha, K)
        self.K = K
        self.size = ns.N_FIELDS + 3 * K

    def _split(self, y):
        k, n = self.K, ns.N_FIELDS
        return y[n:n + k], y[n + k:n + 2 * k], y[n + 2 * k:n + 3 * k]

    def _homogeneous(self, d, a2, p):
        alpha = self.ce.alpha
        return cf.zeta(alpha, d, a2), cf.dzeta_total(alpha, d, a2, p)

    def rhs(self, alpha, d, y):
        """G(Delta*, Y) for one state (1-D) or many (fields along axis 0)."""
        y = np.asarray(y, dtype=float)
        if y.ndim == 2:
            d = np.broadcast_to(d, y.shape[1:])
            return np.stack([self.rhs(alpha, di, yi) for di, yi in zip(d, y.T)], axis=1)
        a2, p = y[0], y[1]
        z, dz = self._homogeneous(d, a2, p)
        rates = self.ce.rates(d, [a2], [p], z, dz, *self._split(y))
        return np.concatenate([ns.rhs_s(alpha, d, y[:ns.N_FIELDS]), *rates])

    def extend(self, d, y6):
        """The extended state whose Sonine vectors zero their rates at (Delta*, a2, p) of ``y6``."""
        z, dz = self._homogeneous(d, y6[0], y6[1])
        return np.concatenate([y6, *self.ce.fixed_point(d, [y6[0]], [y6[1]], z, dz)])

    def project(self, y):
        """Six fields (a2, p, eta*, kappa*, mu*, eps) with the K-term eta*, kappa*, mu* (linear,
        so it maps dY/dx too); ``y`` 1-D or with the fields along axis 0."""
        y = np.asarray(y, dtype=float)
        out = np.array(y[:ns.N_FIELDS], copy=True)
        e_eta, e_a, e_b = self._split(y)
        out[2] = np.tensordot(self.ce.one["shear"][2], e_eta, axes=1)
        out[3] = np.tensordot(self.ce.one["heat"][2], e_a, axes=1)
        out[4] = np.tensordot(self.ce.one["heat"][2], e_b, axes=1)
        return out
